"""The package's shape: no import cycles, no unexplained imports inside functions, small modules.

Imports made inside functions count as edges too: an import circle hidden in a function is still
a circle. ``from pkg import name`` is an edge to ``pkg.name`` when that is a module, else to ``pkg``.
"""

import ast
from pathlib import Path

import tlsim

ROOT = Path(tlsim.__file__).parent


def _modules() -> dict[str, Path]:
    mods = {}
    for path in ROOT.rglob("*.py"):
        parts = ("tlsim",) + path.relative_to(ROOT).with_suffix("").parts
        if parts[-1] == "__init__":
            parts = parts[:-1]
        mods[".".join(parts)] = path
    return mods


def _edges(name: str, path: Path, modules: dict) -> set[str]:
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    out = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[: len(package.split(".")) - (node.level - 1)]
                base = ".".join(anchor + ([base] if base else []))
            targets = [f"{base}.{a.name}" if f"{base}.{a.name}" in modules else base for a in node.names]
        else:
            continue
        out.update(t for t in targets if t in modules and t != name)
    return out


def _cycle(graph: dict[str, set[str]]):
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(node):
        state[node] = 1
        stack.append(node)
        for nxt in sorted(graph[node]):
            if state.get(nxt) == 1:
                return stack[stack.index(nxt) :] + [nxt]
            if nxt not in state:
                found = visit(nxt)
                if found:
                    return found
        stack.pop()
        state[node] = 2
        return None

    for node in sorted(graph):
        if node not in state:
            found = visit(node)
            if found:
                return found
    return None


def test_no_import_cycles():
    modules = _modules()
    graph = {name: _edges(name, path, modules) for name, path in modules.items()}
    cycle = _cycle(graph)
    assert cycle is None, "import cycle: " + " -> ".join(cycle)


def test_the_cycle_finder_finds_one():
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert _cycle({"a": {"b"}, "b": set()}) is None


def test_imports_inside_functions_say_why():
    """Only optional heavy dependencies are imported inside functions, each with a ``# lazy:`` reason."""
    missing = []
    for path in sorted(ROOT.rglob("*.py")):
        lines = path.read_text(encoding="utf-8").splitlines()
        for fn in ast.walk(ast.parse("\n".join(lines))):
            if not isinstance(fn, (ast.FunctionDef, ast.AsyncFunctionDef)):
                continue
            for node in ast.walk(fn):
                if isinstance(node, (ast.Import, ast.ImportFrom)):
                    here, above = lines[node.lineno - 1], lines[node.lineno - 2] if node.lineno > 1 else ""
                    if "# lazy:" not in here and not above.strip().startswith("# lazy:"):
                        missing.append(f"{path.relative_to(ROOT.parent)}:{node.lineno}: {here.strip()}")
    assert not missing, "imports inside functions without a '# lazy:' reason:\n" + "\n".join(sorted(set(missing)))


def test_layering():
    """The network and its training know nothing of deployment or the loop; deployment nothing of the loop."""
    modules = _modules()
    graph = {name: _edges(name, path, modules) for name, path in modules.items()}
    forbidden = {
        "tlsim.vitlr": ("tlsim.deploy", "tlsim.recognition", "tlsim.loop"),
        "tlsim.deploy": ("tlsim.recognition", "tlsim.loop"),
        "tlsim.loop": ("tlsim.suite", "tlsim.envs", "tlsim.bench", "tlsim.run"),
    }
    bad = [
        f"{m} imports {t}"
        for m, targets in graph.items()
        for t in targets
        for layer, banned in forbidden.items()
        if (m == layer or m.startswith(layer + ".")) and t.startswith(banned)
    ]
    assert not bad, "\n".join(bad)


def test_closed_loop_is_built_only_in_tlsim_loop():
    offenders = [
        str(p.relative_to(ROOT.parent))
        for p in ROOT.rglob("*.py")
        if "ClosedLoop(" in p.read_text(encoding="utf-8") and p.parent.name != "loop"
    ]
    assert not offenders, offenders


#: The most lines a module and a function may have (CONTRIBUTING.md).
MAX_FILE_LINES, MAX_FUNCTION_LINES = 600, 80


def test_modules_and_functions_are_small():
    long = []
    for path in sorted(ROOT.rglob("*.py")):
        text = path.read_text(encoding="utf-8")
        rel = path.relative_to(ROOT.parent)
        if text.count("\n") > MAX_FILE_LINES:
            long.append(f"{rel}: {text.count(chr(10))} lines")
        for fn in ast.walk(ast.parse(text)):
            if (
                isinstance(fn, (ast.FunctionDef, ast.AsyncFunctionDef))
                and fn.end_lineno - fn.lineno + 1 > MAX_FUNCTION_LINES
            ):
                long.append(f"{rel}:{fn.lineno} {fn.name}(): {fn.end_lineno - fn.lineno + 1} lines")
    assert not long, "\n".join(long)

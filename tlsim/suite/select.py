"""``--filter EXPR``: a small boolean language over case names and attributes.

``EXPR`` is words joined with ``and``, ``or``, ``not`` and parentheses. A word ``key:pattern``
matches a case attribute (``name``, ``scene``, ``agent``, ``perception``, ``backend``, ``group``,
``tag``) with shell wildcards; ``fast`` matches the fast subset; any other word matches when it is a
substring of the case name or equals one of its tags. Examples::

    fast and perception:gt-boxes
    cross4 and not group:lighting
    tag:arrow or name:grid_*
"""

from __future__ import annotations

import fnmatch
import re

from tlsim.errors import ConfigError

_TOKEN = re.compile(r"\s*(\(|\)|[^\s()]+)")
KEYS = ("name", "scene", "agent", "perception", "backend", "group", "tag")


def _matches(word: str, spec) -> bool:
    if ":" in word:
        key, _, pattern = word.partition(":")
        if key == "tag":
            return any(fnmatch.fnmatchcase(t, pattern) for t in spec.tags)
        if key not in KEYS:
            raise ConfigError(f"--filter: unknown key '{key}'", f"use one of: {', '.join(KEYS)}")
        return fnmatch.fnmatchcase(str(getattr(spec, key)), pattern)
    if word == "fast":
        return spec.fast
    return word in spec.name or word in spec.tags


def compile_filter(expr: str):
    """A predicate ``f(case_spec) -> bool`` for ``expr``; a malformed expression is a ConfigError."""
    tokens = _TOKEN.findall(expr or "")
    pos = 0

    def peek():
        return tokens[pos] if pos < len(tokens) else None

    def take():
        nonlocal pos
        pos += 1
        return tokens[pos - 1]

    def parse_or():
        left = parse_and()
        while peek() == "or":
            take()
            a, b = left, parse_and()
            left = lambda s, a=a, b=b: a(s) or b(s)
        return left

    def parse_and():
        left = parse_not()
        while peek() == "and":
            take()
            a, b = left, parse_not()
            left = lambda s, a=a, b=b: a(s) and b(s)
        return left

    def parse_not():
        if peek() == "not":
            take()
            inner = parse_not()
            return lambda s: not inner(s)
        return parse_atom()

    def parse_atom():
        tok = peek()
        if tok is None or tok in (")", "and", "or"):
            raise ConfigError(
                f"--filter {expr!r}: expected a word at token {pos + 1}", "write e.g. 'fast and not tag:yellow'"
            )
        take()
        if tok == "(":
            inner = parse_or()
            if peek() != ")":
                raise ConfigError(f"--filter {expr!r}: missing ')'", "balance the parentheses")
            take()
            return inner
        if ":" in tok and tok.partition(":")[0] not in KEYS:
            raise ConfigError(f"--filter: unknown key '{tok.partition(':')[0]}'", f"use one of: {', '.join(KEYS)}")
        return lambda s, w=tok: _matches(w, s)

    if not tokens:
        return lambda s: True
    pred = parse_or()
    if pos != len(tokens):
        raise ConfigError(f"--filter {expr!r}: unexpected '{tokens[pos]}'", "join words with and / or / not")
    return pred

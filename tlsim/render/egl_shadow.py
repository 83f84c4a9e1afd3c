"""A smaller shadow map for pybullet's EGL renderer plugin (the largest fixed cost of a frame).

pybullet's EGL plugin draws every ``getCameraImage`` through ``GLInstancingRenderer::renderScene``,
which first renders a 4096 x 4096 depth-only shadow map, whatever ``shadow=`` says. Over Mesa's
llvmpipe, clearing and filling those 16.7 M texels (32 MB) costs about 10 ms a frame and evicts the
caches the ISP then works in. The map only covers a small box around the world origin, and only
geometry within ~0.17 m of the ground there casts into it (its light camera sits 1.17 m from the
origin with a 1 m near plane), so the only shadows it ever adds are soft edges under vehicle
bodies near a junction built on the origin. A 1024-texel map draws those edges with
2 cm instead of 0.5 cm texels: a few edge pixels move by a few DN, nothing else changes.

The plugin sizes the map once, on its first render, as ``min(4096, GL_MAX_TEXTURE_SIZE)``, and
offers no call to change it. :func:`small_shadow_map` answers that one ``glGetIntegerv`` query
with a smaller size: it swaps the plugin's GL loader entry (``glad_glGetIntegerv``, a pointer in
the plugin's data segment, found by name in its ELF symbol table) for a wrapper during the first
render, then puts the original back. Anything unexpected (another build, no symbol table, not
Linux) leaves the plugin untouched, i.e. with its 4096-texel map; so does ``SHADOW_MAP_PX = 4096``.
"""

from __future__ import annotations

import contextlib
import ctypes
import functools
import os
import struct
from typing import Iterator, Optional

#: Shadow-map size [texels] given to the EGL plugin (its own default is 4096).
SHADOW_MAP_PX = 1024
_GL_MAX_TEXTURE_SIZE = 0x0D33
_SLOT = b"glad_glGetIntegerv"
_GetIntegerv = ctypes.CFUNCTYPE(None, ctypes.c_uint, ctypes.POINTER(ctypes.c_int))


@functools.lru_cache(maxsize=4)
def _elf_object_symbol(path: str, name: bytes) -> Optional[int]:
    """Address (relative to the load base) of a pointer-sized data symbol of a 64-bit ELF, or None."""
    with open(path, "rb") as fh:
        data = fh.read()
    if data[:4] != b"\x7fELF" or data[4] != 2 or data[5] != 1:  # 64-bit, little-endian
        return None
    (phoff, shoff) = struct.unpack_from("<QQ", data, 0x20)
    phentsize, phnum, shentsize, shnum = struct.unpack_from("<HHHH", data, 0x36)
    loads = [struct.unpack_from("<IIQQ", data, phoff + i * phentsize) for i in range(phnum)]
    first = next((ph for ph in loads if ph[0] == 1), None)  # PT_LOAD
    if first is None or first[2] != 0 or first[3] != 0:  # the base is then the mapping of offset 0
        return None
    sections = [struct.unpack_from("<IIQQQQIIQQ", data, shoff + i * shentsize) for i in range(shnum)]
    for _, sh_type, _, _, offset, size, link, _, _, entsize in sections:
        if sh_type not in (2, 11) or entsize != 24:  # SHT_SYMTAB, SHT_DYNSYM
            continue
        strtab = sections[link][4]
        for st_name, st_info, _, _, value, st_size in struct.iter_unpack("<IBBHQQ", data[offset : offset + size]):
            if st_info & 0xF == 1 and st_size == 8 and data.startswith(name + b"\0", strtab + st_name):
                return value
    return None


def _load_base(path: str) -> Optional[int]:
    """Where the shared object ``path`` is mapped in this process (its mapping of file offset 0)."""
    real = os.path.realpath(path)
    try:
        with open("/proc/self/maps") as fh:
            for line in fh:
                parts = line.split()
                if len(parts) >= 6 and parts[5] == real and int(parts[2], 16) == 0:
                    return int(parts[0].split("-")[0], 16)
    except OSError:
        return None
    return None


@contextlib.contextmanager
def small_shadow_map(plugin_path: Optional[str], size_px: Optional[int] = None) -> Iterator[bool]:
    """While active, the EGL plugin at ``plugin_path`` sizes a new shadow map at most ``size_px``
    (default :data:`SHADOW_MAP_PX`; 4096 gives the plugin's own map). Yields whether it could hook in."""
    size_px = SHADOW_MAP_PX if size_px is None else int(size_px)
    slot = None
    try:
        if plugin_path:
            offset, base = _elf_object_symbol(plugin_path, _SLOT), _load_base(plugin_path)
            if offset is not None and base is not None:
                slot = ctypes.c_void_p.from_address(base + offset)
    except (OSError, struct.error, ValueError, IndexError):
        slot = None
    if slot is None or not slot.value:
        yield False
        return
    original_ptr = slot.value
    original = _GetIntegerv(original_ptr)

    def get_integerv(pname, out):
        original(pname, out)
        if pname == _GL_MAX_TEXTURE_SIZE and out[0] > size_px:
            out[0] = size_px

    wrapper = _GetIntegerv(get_integerv)
    slot.value = ctypes.cast(wrapper, ctypes.c_void_p).value
    try:
        yield True
    finally:
        slot.value = original_ptr

"""Give freed heap memory back to the system (glibc's ``malloc_trim``).

A crack update frees many mid-sized arrays (old and new cell parts, the
patch's scratch); glibc keeps such memory in its arenas, so a growth run's
resident size climbs by hundreds of MB it no longer uses. Off glibc (or
when the C library cannot be loaded) this is a no-op.
"""

from __future__ import annotations

import ctypes
import ctypes.util
from functools import lru_cache


@lru_cache(maxsize=1)
def _trim():
    """glibc's ``malloc_trim`` (None off glibc)."""
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6")
        fn = libc.malloc_trim
    except (OSError, AttributeError):
        return None
    fn.argtypes = [ctypes.c_size_t]
    fn.restype = ctypes.c_int
    return fn


def release_free_memory() -> bool:
    """Return the heap's free pages to the system; True when some were
    released (False off glibc)."""
    fn = _trim()
    return bool(fn(0)) if fn is not None else False

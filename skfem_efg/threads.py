"""How many threads numba's kernels use for a piece of work, and the pool
that runs a kernel's parts on them.

The assembly and MLS kernels are compiled serial with ``nogil=True`` and
take their part ``p`` of ``n`` as arguments; :func:`run_parts` runs the
``n`` parts at once on Python threads (the GIL is released inside). A
``parallel=True`` kernel would do the same through numba's thread pool,
but compiling its parallel loops costs several seconds a kernel on first
use (issue #22, cold start); a serial kernel compiles in a fraction.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from concurrent.futures import ThreadPoolExecutor
from contextlib import contextmanager

#: work items (cells, points) below which one thread is faster: waking the
#: pool costs more than the work, and on a loaded machine every parallel
#: region waits for a time slice
SMALL = 2000

_POOLS: dict[int, ThreadPoolExecutor] = {}


@contextmanager
def threads_for(work: int) -> Iterator[None]:
    """Run the numba kernels inside on one thread when ``work`` is small."""
    if work >= SMALL:
        yield
        return
    import numba  # lazy: the pure-FE model uses this module and never loads numba

    old = numba.get_num_threads()
    numba.set_num_threads(1)
    try:
        yield
    finally:
        numba.set_num_threads(old)


def nparts() -> int:
    """The number of parts a kernel's work is cut into: numba's thread
    count (``NUMBA_NUM_THREADS``, ``numba.set_num_threads``, 1 inside
    :func:`threads_for` of small work)."""
    import numba

    return int(numba.get_num_threads())


def run_parts(n: int, part: Callable[..., object], *args: object) -> None:
    """Call ``part(p, n, *args)`` for p = 0 … n − 1 at once on n threads
    (n from :func:`nparts`); ``part`` is a ``nogil`` kernel whose parts
    write disjoint pieces of its outputs."""
    if n <= 1:
        part(0, 1, *args)
        return
    pool = _POOLS.get(n)
    if pool is None:
        pool = _POOLS.setdefault(n, ThreadPoolExecutor(n - 1, thread_name_prefix="skfem_efg"))
    futures = [pool.submit(part, p, n, *args) for p in range(1, n)]
    try:
        part(0, n, *args)
    finally:
        for f in futures:
            f.result()

"""How many threads numba's parallel kernels use for a piece of work."""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager

#: work items (cells, points) below which one thread is faster: waking the
#: pool costs more than the work, and on a loaded machine every parallel
#: region waits for a time slice
SMALL = 2000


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

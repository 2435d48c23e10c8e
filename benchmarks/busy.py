"""A loaded machine for the benchmarks: one other process busy on a whole
core while inside :func:`one_core_busy` (started and stopped here)."""

from __future__ import annotations

import subprocess
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager


@contextmanager
def one_core_busy() -> Iterator[None]:
    """One other process spinning on a whole core while inside."""
    spin = subprocess.Popen([sys.executable, "-c", "while True: pass"])
    try:
        time.sleep(1.0)  # let it take its core
        yield
    finally:
        spin.kill()
        spin.wait()

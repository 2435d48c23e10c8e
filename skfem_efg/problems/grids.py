"""Node coordinates for the problems: fine round a feature, graded beyond."""

from __future__ import annotations

import numpy as np
from numpy import ndarray


def graded_axis(h: float, fine: float, width: float, growth: float = 1.25) -> ndarray:
    """Node coordinates on [−width, width]: spacing h on [−fine, fine],
    growing by ``growth`` a cell beyond."""
    inner = np.arange(-fine, fine + 1e-9, h)
    out, step = [fine], h
    while out[-1] < width - 1e-9:
        step *= growth
        out.append(min(width, out[-1] + step))
    return np.unique(np.round(np.concatenate([-np.array(out[::-1]), inner, np.array(out)]), 9))

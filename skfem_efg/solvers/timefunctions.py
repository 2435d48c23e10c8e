"""Time functions f(t) for loads and prescribed motions (dimensionless
multipliers of a load or motion amplitude; t in seconds).

Each is a small callable object with ``__call__(t)`` vectorised over t and
``integral(t0, t1)`` (exact), so prescribed velocities integrate to
displacements without quadrature error.
"""

from __future__ import annotations

from bisect import bisect_right

import numpy as np
from numpy import ndarray
from numpy.typing import ArrayLike


class TimeFunction:
    """Base class: piecewise-linear functions given by breakpoints."""

    def __init__(self, times: ndarray, values: ndarray, after: float | None = None):
        times = np.asarray(times, dtype=float)
        values = np.asarray(values, dtype=float)
        if times.ndim != 1 or times.shape != values.shape or times.size < 1:
            raise ValueError("time function: times and values must be 1D arrays of one length")
        if not (np.all(np.isfinite(times)) and np.all(np.isfinite(values))):
            raise ValueError("time function: non-finite times or values")
        if np.any(np.diff(times) <= 0):
            raise ValueError("time function: times must increase strictly")
        self.times = times
        self.values = values
        self.after = values[-1] if after is None else float(after)
        self._setup()

    def _setup(self) -> None:
        """Python lists and cumulative areas for fast scalar evaluation."""
        self._T = [float(x) for x in self.times]
        self._V = [float(x) for x in self.values]
        area = [0.0]
        for k in range(len(self._T) - 1):
            area.append(area[-1] + 0.5 * (self._V[k] + self._V[k + 1])
                        * (self._T[k + 1] - self._T[k]))
        self._A = area

    def _scalar(self, t: float) -> float:
        T, V = self._T, self._V
        if t < T[0]:
            return V[0]
        if t > T[-1]:
            return self.after
        k = bisect_right(T, t) - 1
        if k >= len(T) - 1:
            return V[-1] if t == T[-1] else self.after
        w = (t - T[k]) / (T[k + 1] - T[k])
        return V[k] + w * (V[k + 1] - V[k])

    def __call__(self, t):
        if isinstance(t, (float, int)):
            return self._scalar(float(t))
        t = np.asarray(t, dtype=float)
        out = np.array([self._scalar(x) for x in t.ravel()]).reshape(t.shape)
        return out if out.ndim else float(out)

    def _antiderivative(self, t: float) -> float:
        """∫_{times[0]}^{t} f, extended as constant before and after."""
        T, V, A = self._T, self._V, self._A
        if t <= T[0]:
            return V[0] * (t - T[0])
        if t >= T[-1]:
            return A[-1] + self.after * (t - T[-1])
        k = bisect_right(T, t) - 1
        vt = self._scalar(t)
        return A[k] + 0.5 * (V[k] + vt) * (t - T[k])

    def integral(self, t0: float, t1: float) -> float:
        """∫_{t0}^{t1} f(t) dt, exact for these piecewise-linear functions."""
        return self._antiderivative(t1) - self._antiderivative(t0)

    def __repr__(self):
        return f"<{type(self).__name__} {len(self.times)} breakpoints>"


class Constant(TimeFunction):
    """f(t) = value for all t."""

    def __init__(self, value: float = 1.0):
        super().__init__([0.0], [value], after=value)


class Step(TimeFunction):
    """0 before t0, value from t0 on."""

    def __init__(self, t0: float = 0.0, value: float = 1.0):
        if not (np.isfinite(t0) and np.isfinite(value)):
            raise ValueError("step: non-finite time or value")
        self.times = np.array([float(t0)])
        self.values = np.array([float(value)])
        self.after = float(value)
        self._t0 = float(t0)

    def _scalar(self, t: float) -> float:
        return self.after if t >= self._t0 else 0.0

    def integral(self, t0: float, t1: float) -> float:
        lo, hi = max(t0, self._t0), max(t1, self._t0)
        return self.after * (hi - lo)


class RampHold(TimeFunction):
    """Linear ramp from 0 at t = 0 to ``value`` at t1, then held (the seed's
    beam: v(t) = v₀ t/t₁, then v₀)."""

    def __init__(self, t1: float, value: float = 1.0):
        if not t1 > 0:
            raise ValueError(f"ramp time must be positive, got {t1}")
        super().__init__([0.0, t1], [0.0, value], after=value)


class Triangle(TimeFunction):
    """σ(t) = value·(T₁ − t)/T₁ for 0 ≤ t ≤ T₁, 0 after (the seed's shear
    wall pulse)."""

    def __init__(self, T1: float, value: float = 1.0):
        if not T1 > 0:
            raise ValueError(f"pulse duration must be positive, got {T1}")
        super().__init__([0.0, T1], [value, 0.0], after=0.0)


class Tabulated(TimeFunction):
    """Linear interpolation in a table (t_i, f_i); constant outside."""

    def __init__(self, times: ArrayLike, values: ArrayLike):
        super().__init__(times, values)


def as_time_function(f: TimeFunction | float) -> TimeFunction:
    """A TimeFunction from a number (constant) or a TimeFunction."""
    if isinstance(f, TimeFunction):
        return f
    if isinstance(f, (int, float, np.integer, np.floating)) and not isinstance(f, bool):
        return Constant(float(f))
    raise ValueError(f"time functions are TimeFunction objects or numbers, got "
                     f"{type(f).__name__} (plain callables cannot be integrated exactly "
                     f"nor checkpointed)")

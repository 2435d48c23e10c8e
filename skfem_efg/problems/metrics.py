"""Summary metrics of fracture runs for the results table of a study.

Names used by the study table (see docs/studies.md): ``peak_K_I``,
``t_peak_K_I``, ``initiation_time``, ``crack_length``, ``crack_angle_deg``.
"""

from __future__ import annotations

import numpy as np
from numpy import ndarray


def crack_path_metrics(path: ndarray) -> dict:
    """Length and direction of a grown crack path.

    path : (m, 2) vertices from the initial tip to the final tip [m].
    Returns ``crack_length`` (sum of segment lengths) and ``crack_angle_deg``
    (direction of the chord initial → final tip, from the x-axis, in
    (−180, 180]; None for a crack that did not grow)."""
    p = np.asarray(path, dtype=float)
    if p.ndim != 2 or p.shape[1] != 2 or len(p) < 1:
        raise ValueError(f"crack path must be (m, 2) vertices, got shape {p.shape}")
    if not np.all(np.isfinite(p)):
        raise ValueError("crack path has non-finite coordinates")
    length = float(np.hypot(*np.diff(p, axis=0).T).sum()) if len(p) > 1 else 0.0
    chord = p[-1] - p[0]
    angle = float(np.degrees(np.arctan2(chord[1], chord[0]))) if length > 0 else None
    return {"crack_length": length, "crack_angle_deg": angle}


def history_metrics(t: ndarray, K_I: ndarray, initiation_time: float | None = None) -> dict:
    """Peak of a K_I history and when it occurred.

    t : (n,) times [s]; K_I : (n,) [Pa√m]; ``initiation_time`` as the
    solver reports it (None: the crack never grew)."""
    t = np.asarray(t, dtype=float)
    K = np.asarray(K_I, dtype=float)
    if t.shape != K.shape or t.ndim != 1 or t.size == 0:
        raise ValueError(f"t and K_I must be equal-length 1D arrays, got {t.shape}, {K.shape}")
    if not np.all(np.isfinite(K)):
        raise ValueError(f"K_I history has non-finite values (first at t = "
                         f"{t[~np.isfinite(K)][0]})")
    i = int(np.argmax(K))
    return {"peak_K_I": float(K[i]), "t_peak_K_I": float(t[i]),
            "initiation_time": None if initiation_time is None else float(initiation_time)}


def fracture_metrics(t: ndarray, K_I: ndarray, path: ndarray,
                     initiation_time: float | None = None) -> dict:
    """:func:`history_metrics` and :func:`crack_path_metrics` in one dict."""
    return {**history_metrics(t, K_I, initiation_time), **crack_path_metrics(path)}

"""matplotlib charts of results (Agg canvas, no display needed).

Every function returns the ``matplotlib.figure.Figure`` and, given
``path``, also writes it atomically (format from the suffix: .png, .pdf,
.svg). Figures are built without ``pyplot``, so nothing depends on a
display or on pyplot's global state.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from numpy import ndarray

from ..files import check_folder, write_atomically
from .vtk import cavities_of, cavity_outline, cracks_of, region_edges

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from ..model import Model


def _figure(size=(6.4, 4.0)):
    from matplotlib.figure import Figure  # heavy: loaded with the first chart

    fig = Figure(figsize=size)
    return fig, fig.add_subplot()


def save(fig: Figure, path: str | Path | None, dpi: int = 120) -> Path | None:
    """Write a figure atomically (format from the suffix); None: nothing."""
    if path is None:
        return None
    path = Path(path)
    fmt = path.suffix.lstrip(".").lower() or "png"
    check_folder(path.parent)
    return write_atomically(path, lambda tmp: fig.savefig(tmp, dpi=dpi, format=fmt))


def _series(name: str, t, y, cols: int | None = None) -> tuple[ndarray, ndarray]:
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    if t.ndim != 1:
        raise ValueError(f"{name}: times must be a 1D array, got shape {t.shape}")
    if y.shape[0] != t.size:
        raise ValueError(f"{name}: {y.shape[0]} values for {t.size} times")
    if cols is not None and y.ndim == 2 and y.shape[1] > cols:
        raise ValueError(f"{name}: at most {cols} columns, got {y.shape[1]}")
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(y))):
        raise ValueError(f"{name}: non-finite values")
    return t, y


def _finish_time_plot(fig, ax, time_unit: float, ylabel: str, title: str, path):
    """Axis labels (t in µs or in units of ``time_unit`` s), title, grid,
    legend; saves to ``path`` (if given) and returns the figure."""
    ax.set_xlabel("t [µs]" if time_unit == 1e-6 else f"t [{time_unit:g} s]")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    save(fig, path)
    return fig


def sif_history(times: ndarray, K: Mapping[str, ndarray], K_Ic: float,
                path: str | Path | None = None, time_unit: float = 1e-6,
                title: str | None = None) -> Figure:
    """Stress-intensity histories of crack tips normalised by the
    toughness K_Ic.

    times : (nt,) array shared by all tips, or a mapping tip → (nt,);
    K : mapping tip name → (nt,) K_I or (nt, 2) [K_I, K_II] (same units as
    K_Ic); time_unit : seconds per plotted unit (µs by default).
    """
    if not (np.isfinite(K_Ic) and K_Ic > 0):
        raise ValueError(f"K_Ic must be positive, got {K_Ic}")
    if not K:
        raise ValueError("no crack tips to plot")
    fig, ax = _figure()
    for name, k in K.items():
        t = times[name] if isinstance(times, Mapping) else times
        t, k = _series(f"tip {name!r}", t, k, cols=2)
        k = k.reshape(t.size, -1)
        (line,) = ax.plot(t / time_unit, k[:, 0] / K_Ic, label=f"{name}: K_I")
        if k.shape[1] == 2:
            ax.plot(t / time_unit, k[:, 1] / K_Ic, "--", color=line.get_color(),
                    label=f"{name}: K_II")
    ax.axhline(1.0, color="k", lw=0.8, ls=":", label="K = K_Ic")
    return _finish_time_plot(fig, ax, time_unit, "K / K_Ic",
                             title or "stress-intensity factors", path)


def crack_speeds(times: ndarray, speeds: Mapping[str, ndarray], path: str | Path | None = None,
                 time_unit: float = 1e-6, title: str | None = None) -> Figure:
    """Crack-tip speeds [m/s] against time: ``times`` (nt,) shared by all
    tips or a mapping tip → (nt,), ``speeds`` mapping tip name → (nt,) (a
    growth driver's ``data()["speed"]`` columns)."""
    if not speeds:
        raise ValueError("no crack tips to plot")
    fig, ax = _figure()
    for name, v in speeds.items():
        t = times[name] if isinstance(times, Mapping) else times
        t, v = _series(f"tip {name!r}", t, v)
        ax.plot(t / time_unit, v, label=name)
    return _finish_time_plot(fig, ax, time_unit, "crack speed [m/s]",
                             title or "crack-tip speeds", path)


def _outline_edges(model) -> ndarray:
    """(k, 2, 2) segments of the mesh boundary."""
    mesh = model.mesh
    f = mesh.facets[:, mesh.boundary_facets()]
    return np.stack([mesh.p[:, f[0]].T, mesh.p[:, f[1]].T], axis=1)


def crack_paths(model: Model, cracks: Sequence | None = None, reference: Mapping | None = None,
                path: str | Path | None = None, regions: bool = True, title: str | None = None,
                view: tuple | None = None) -> Figure:
    """Crack paths on the outline of the model (mesh boundary, cavities and,
    with ``regions``, the FE/EFG/interface borders).

    cracks : list of cracks (default: the model's); reference : optional
    mapping name → (k, 2) polyline (e.g. an experiment's path), dashed;
    view : (x0, x1, y0, y1) window (default: the whole body).
    """
    from matplotlib.collections import LineCollection  # heavy, as in _figure

    cracks = cracks_of(model) if cracks is None else list(cracks)
    fig, ax = _figure((6.4, 6.4 * max(np.ptp(model.mesh.p[1]), 1e-300)
                       / max(np.ptp(model.mesh.p[0]), 1e-300) * 0.9 + 1.0))
    ax.add_collection(LineCollection(_outline_edges(model), colors="k", linewidths=1.0))
    if regions:
        e = region_edges(model, np.arange(model.mesh.nelements))
        p = model.mesh.p
        seg = np.stack([p[:, e[0]].T, p[:, e[1]].T], axis=1)
        ax.add_collection(LineCollection(seg, colors="0.6", linewidths=0.7,
                                         label="FE / EFG / interface borders"))
    for cav in cavities_of(model):
        for loop in cavity_outline(cav):
            ax.fill(loop[:, 0], loop[:, 1], facecolor="0.85", edgecolor="k", lw=1.0)
    for c in cracks:
        p = np.asarray(c.points)
        (line,) = ax.plot(p[:, 0], p[:, 1], "-", lw=2, label=c.name)
        for tip, _ in c.tip_points:
            ax.plot(*tip, "o", color=line.get_color(), ms=4)
    for name, q in (reference or {}).items():
        q = np.asarray(q, dtype=float)
        if q.ndim != 2 or q.shape[1] != 2:
            raise ValueError(f"reference path {name!r} must have shape (k, 2), got {q.shape}")
        ax.plot(q[:, 0], q[:, 1], "--", lw=1.2, label=name)
    ax.set_aspect("equal")
    ax.autoscale_view()
    if view is not None:
        ax.set_xlim(view[0], view[1])
        ax.set_ylim(view[2], view[3])
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.set_title(title or "crack paths")
    if cracks or reference:
        ax.legend(fontsize=8)
    fig.tight_layout()
    save(fig, path)
    return fig


def reactions(histories: Mapping[str, Mapping], path: str | Path | None = None,
              time_unit: float = 1e-6, components: str = "xy",
              title: str | None = None) -> Figure:
    """Reaction forces against time from :class:`ReactionHistory` data
    (mapping name → {"t": (nt,), "force": (nt, 2)}, e.g.
    ``Result.histories`` filtered to reactions)."""
    if components not in ("x", "y", "xy"):
        raise ValueError(f"components must be 'x', 'y' or 'xy', got {components!r}")
    if not histories:
        raise ValueError("no reaction histories to plot")
    fig, ax = _figure()
    for name, h in histories.items():
        if "t" not in h or "force" not in h:
            raise ValueError(f"reaction history {name!r} needs 't' and 'force'")
        t, F = _series(f"reaction {name!r}", h["t"], h["force"])
        for c in components:
            ax.plot(t / time_unit, F[:, "xy".index(c)], label=f"{name}: R_{c}")
    return _finish_time_plot(fig, ax, time_unit, "reaction force", title or "reactions", path)


def energy_balance(history: Mapping, path: str | Path | None = None, time_unit: float = 1e-6,
                   title: str | None = None, ylabel: str = "energy") -> Figure:
    """Kinetic, strain energy, external work and the balance T + W − W_ext
    from :class:`EnergyHistory` data ({"t", "kinetic", "strain", "work",
    "balance"})."""
    need = ("t", "kinetic", "strain", "work")
    missing = [k for k in need if k not in history]
    if missing:
        raise ValueError(f"energy history lacks {missing}")
    t = np.asarray(history["t"], dtype=float)
    fig, ax = _figure()
    for key in ("kinetic", "strain", "work"):
        _, y = _series(key, t, history[key])
        ax.plot(t / time_unit, y, label={"work": "external work"}.get(key, key))
    bal = (np.asarray(history["balance"]) if "balance" in history
           else np.asarray(history["kinetic"]) + np.asarray(history["strain"])
           - np.asarray(history["work"]))
    ax.plot(t / time_unit, bal, "k--", lw=1, label="T + W − W_ext")
    return _finish_time_plot(fig, ax, time_unit, ylabel, title or "energy balance", path)


def error_vs_time(results: Mapping[str, tuple], path: str | Path | None = None,
                  xlabel: str = "run time [s]", ylabel: str = "relative error",
                  title: str | None = None,
                  labels: Mapping[str, Sequence[str]] | None = None) -> Figure:
    """Error against run time, log–log, one line per method: mapping
    method → (times (k,), errors (k,)); |error| is plotted; labels :
    optional mapping method → k point labels (e.g. grid sizes)."""
    if not results:
        raise ValueError("no results to plot")
    fig, ax = _figure()
    for k, (name, (t, e)) in enumerate(results.items()):
        t, e = _series(f"method {name!r}", t, e)
        if np.any(t <= 0):
            raise ValueError(f"method {name!r}: run times must be positive")
        ax.loglog(t, np.abs(e), "os^Dv<>"[k % 7] + "-", label=name)
        names = (labels or {}).get(name)
        if names is not None:
            if len(names) != t.size:
                raise ValueError(f"method {name!r}: {len(names)} labels for {t.size} points")
            for x, y, text in zip(t, np.abs(e), names):
                ax.annotate(str(text), (x, y), fontsize=7, textcoords="offset points",
                            xytext=(4, 4))
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title or "error against run time")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    save(fig, path)
    return fig

"""Off-screen pyvista pictures of a model state (PNG).

:func:`render` draws the deformed body (displacements × a scale factor)
coloured by a stress component, the outlines of the FE / EFG / interface
regions, the crack faces (both sides, so openings show) and cavity
outlines. pyvista is an optional dependency (``pip install
"skfem_efg[viz]"``), imported only here, on the first call; it renders
without a display (``pyvista.OFF_SCREEN``).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy import ndarray

from ..files import check_folder, write_atomically
from ..partition import find_cells
from .vtk import (
    NodalFields,
    cavities_of,
    cavity_outline,
    region_edges,
    resolve_cracks,
)

if TYPE_CHECKING:
    from types import ModuleType

    from ..geometry import Crack
    from ..model import Model
    from ..solvers.explicit import Explicit, State

COMPONENTS = ("sigma_xx", "sigma_yy", "sigma_xy", "von_mises")
#: largest window side [pixels]: VTK aborts the process (std::bad_alloc) on huge windows
MAX_SIDE = 8192
INSTALL_HINT = 'pip install "skfem_efg[viz]"'


def import_pyvista() -> ModuleType:
    """pyvista set up for off-screen rendering, or an ImportError with the
    install hint."""
    try:
        import pyvista  # optional (the [viz] extra)
    except ImportError as err:
        raise ImportError(f"rendering needs pyvista, which is not installed ({err}); "
                          f"install it with: {INSTALL_HINT}") from None
    pyvista.OFF_SCREEN = True
    return pyvista


def _deformed(model, u: ndarray, x: ndarray, scale: float) -> ndarray:
    """x + scale·u^h(x) for points (2, n); points outside the mesh (or in
    a cavity) stay where they are."""
    out = x.copy()
    cells = find_cells(model.mesh, x)
    ok = np.nonzero(cells >= 0)[0]
    if ok.size:
        try:
            out[:, ok] += scale * (model.probes_at(x[:, ok], cells[ok]) @ u).reshape(2, -1)
        except (ValueError, np.linalg.LinAlgError):
            pass  # e.g. a point that sees no EFG node: drawn undeformed
    return out


def _frame(pl, x: ndarray, w: int, h: int) -> None:
    """Parallel projection on the xy plane with the body in the left 80 %
    (the colour bar on the right) and below the top 12 % (the title)."""
    lo, hi = x.min(axis=1), x.max(axis=1)
    dx, dy = max(hi[0] - lo[0], 1e-300), max(hi[1] - lo[1], 1e-300)
    aspect = w / h
    half = 0.5 * max(dy / 0.76, dx / (0.8 * aspect))  # half the visible height
    vw, vh = 2 * half * aspect, 2 * half
    c = 0.5 * (lo + hi)
    fx = c[0] + (0.5 - 0.43) * vw  # body centre at 43 % of the width
    fy = c[1] + (0.5 - 0.45) * vh  # ... and 45 % of the height
    cam = pl.camera
    cam.enable_parallel_projection()
    cam.focal_point = (fx, fy, 0.0)
    cam.position = (fx, fy, 10.0 * max(dx, dy))
    cam.up = (0.0, 1.0, 0.0)
    cam.parallel_scale = half
    pl.renderer.ResetCameraClippingRange()


def _crack_faces(crack, size: float, n: int = 16) -> list[ndarray]:
    """The two faces of a crack as polylines (2, k) offset by ±δ normal to
    it; the tips are shared."""
    p = np.asarray(crack.points, dtype=float)
    pts, nrm = [], []
    for i in range(p.shape[0] - 1):
        s = np.linspace(0.0, 1.0, n + 1)[:-1] if i < p.shape[0] - 2 else np.linspace(0, 1, n + 1)
        d = p[i + 1] - p[i]
        pts.append(p[i][:, None] + d[:, None] * s)
        nrm.append(np.repeat((np.array([-d[1], d[0]]) / np.hypot(*d))[:, None], s.size, axis=1))
    x, nv = np.concatenate(pts, axis=1), np.concatenate(nrm, axis=1)
    delta = 1e-7 * size
    w = np.ones(x.shape[1])
    if crack.tips in ("start", "both"):
        w[0] = 0.0
    if crack.tips in ("end", "both"):
        w[-1] = 0.0
    return [x + delta * w * nv, x - delta * w * nv]


def render(path: str | Path, model: Model, u: ndarray, component: str = "von_mises",
           scale: float | None = None, cracks: Sequence[Crack] | None = None,
           window_size: tuple = (1200, 600),
           regions: bool = True, cmap: str | None = None, title: str | None = None,
           show_edges: bool = False, view: tuple | None = None,
           clim: tuple | None = None) -> Path:
    """Write a PNG of the deformed model coloured by a stress component.

    path : PNG file (written atomically); u : (N,) DOFs; component : one
    of ``sigma_xx``, ``sigma_yy``, ``sigma_xy``, ``von_mises`` (stress
    units of the model); scale : displacement magnification (None: the
    largest displacement drawn as 5 % of the body's size; 0: undeformed);
    cracks : None (the model's), a list or a callable; window_size :
    (width, height) in pixels, 16 to :data:`MAX_SIDE` each; regions :
    draw FE/EFG/interface outlines;
    cmap : a matplotlib colour map (default ``coolwarm`` for signed
    components, ``viridis`` for von Mises); view : (x0, x1, y0, y1) window
    to show (default: the whole body; the colour range is then that of
    the nodes inside); clim : (low, high) colour range (fixed ranges and a
    fixed ``scale`` keep the frames of a film comparable). Returns the
    path.
    """
    if component not in COMPONENTS:
        raise ValueError(f"component must be one of {COMPONENTS}, got {component!r}")
    w, h = (int(v) for v in window_size)
    if w < 16 or h < 16:
        raise ValueError(f"window_size must be at least 16×16 pixels, got {window_size}")
    if w > MAX_SIDE or h > MAX_SIDE:
        raise ValueError(f"window_size must be at most {MAX_SIDE}×{MAX_SIDE} pixels, got "
                         f"{window_size}")
    u = np.asarray(u, dtype=float)
    if u.shape != (model.N,):
        raise ValueError(f"u must have shape ({model.N},), got {u.shape}")
    if not np.all(np.isfinite(u)):
        raise ValueError(f"u has non-finite values at {np.count_nonzero(~np.isfinite(u))} of "
                         f"its {model.N} DOFs: nothing to render")
    pv = import_pyvista()
    path = Path(path)
    check_folder(path.parent)
    nf = NodalFields(model)
    uh = nf.values(u)
    s, vm = nf.stress(u)
    field = vm if component == "von_mises" else s[COMPONENTS.index(component)]
    if view is not None:
        view = tuple(float(v) for v in view)
        if len(view) != 4 or not (view[0] < view[1] and view[2] < view[3]):
            raise ValueError(f"view must be (x0, x1, y0, y1) with x0 < x1, y0 < y1, got {view}")
    size = float(np.ptp(nf.points, axis=1).max()) if view is None else max(
        view[1] - view[0], view[3] - view[2])
    umax = float(np.hypot(*uh).max())
    if scale is None:
        scale = 0.05 * size / umax if umax > 0 else 0.0
    if not (np.isfinite(scale) and scale >= 0):
        raise ValueError(f"scale must be a non-negative number, got {scale}")
    xd = nf.points + scale * uh
    z = np.zeros(xd.shape[1])
    cells = np.c_[np.full(nf.cells.size, 4), nf.connectivity.T].ravel()
    body = pv.UnstructuredGrid(cells, np.full(nf.cells.size, pv.CellType.QUAD),
                               np.c_[xd.T, z])
    body.point_data[component] = field
    if clim is not None:
        clim = tuple(float(c) for c in clim)
        if len(clim) != 2 or not clim[0] < clim[1]:
            raise ValueError(f"clim must be (low, high) with low < high, got {clim}")
    elif view is not None:
        inside = ((nf.points[0] >= view[0]) & (nf.points[0] <= view[1])
                  & (nf.points[1] >= view[2]) & (nf.points[1] <= view[3]))
        if inside.any():
            clim = (float(field[inside].min()), float(field[inside].max()))
    if cmap is None:
        cmap = "viridis" if component == "von_mises" else "coolwarm"
    with pv.vtk_verbosity("off"):  # no "bad X server" chatter when headless
        return _draw(pv, path, model, u, uh, nf, xd, body, component, cmap, scale, cracks,
                     (w, h), regions, title, show_edges, size, view, clim)


def _draw(pv, path, model, u, uh, nf, xd, body, component, cmap, scale, cracks, wh, regions,
          title, show_edges, size, view, clim) -> Path:
    w, h = wh
    z = np.zeros(xd.shape[1])
    if view is not None:  # only the part in the window: the colour bar stays clear
        body = body.clip_box((view[0], view[1], view[2], view[3], -1.0, 1.0), invert=False)
    pl = pv.Plotter(off_screen=True, window_size=(w, h))
    pl.set_background("white")
    pl.add_mesh(body, scalars=component, cmap=cmap, show_edges=show_edges, clim=clim,
                edge_color="gray", scalar_bar_args={"title": component, "color": "black",
                                                   "vertical": True, "position_x": 0.88,
                                                   "position_y": 0.1, "height": 0.8})

    def polyline(x2, color, width):
        x3 = np.c_[x2.T, np.zeros(x2.shape[1])]
        pl.add_mesh(pv.lines_from_points(x3), color=color, line_width=width)

    if regions:
        e = region_edges(model, nf.cells)
        if e.size:
            renum = np.full(model.mesh.nvertices, -1)
            renum[nf.vertices] = np.arange(nf.vertices.size)
            pts = np.c_[xd.T, z]
            lines = np.c_[np.full(e.shape[1], 2), renum[e].T].ravel()
            pl.add_mesh(pv.PolyData(pts, lines=lines), color="black", line_width=2)
    for crack in resolve_cracks(model, cracks):
        for face in _crack_faces(crack, size):
            polyline(_deformed(model, u, face, scale), "red", 3)
    for cav in cavities_of(model):
        for loop in cavity_outline(cav):
            x = loop.T
            c = x.mean(axis=1, keepdims=True)
            x = np.c_[x, x[:, :1]]
            polyline(_deformed(model, u, c + (x - c) * (1 + 1e-6), scale), "black", 2)
    _frame(pl, xd if view is None else np.array([view[:2], view[2:]]), w, h)
    label = title if title is not None else f"{component}, displacements × {scale:.3g}"
    pl.add_text(label, position="upper_left", font_size=10, color="black")
    try:
        write_atomically(path, lambda tmp: pl.screenshot(tmp, window_size=(w, h)))
    finally:
        pl.close()
    return path


class RenderSeries:
    """Recorder for :meth:`Explicit.run`: a PNG render every ``every``
    steps (and the first and last), ``folder/NAME_NNNN.png`` (frames for a
    film). ``model`` and ``cracks`` as for :class:`~skfem_efg.output.vtk.VTKSeries`;
    the other arguments go to :func:`render`. pyvista is checked at once."""

    def __init__(self, model: Model | Callable[[], Model], folder: str | Path, every: int = 1,
                 name: str = "frame", cracks: Sequence[Crack] | None = None,
                 **render_kw: Any):
        if int(every) != every or every < 1:
            raise ValueError(f"every must be a positive integer, got {every}")
        import_pyvista()
        self.every = int(every)
        self.name = f"render {name}"
        self.stem = name
        self.folder = check_folder(folder)
        self._model, self._cracks = model, cracks
        self.kw = render_kw
        self.files: list = []
        self._t: list = []

    def start(self, solver: Explicit) -> None:
        self.files, self._t = [], []

    def record(self, solver: Explicit, st: State) -> None:
        model = self._model() if callable(self._model) else self._model
        path = self.folder / f"{self.stem}_{len(self.files):04d}.png"
        kw = dict(self.kw)
        kw.setdefault("title", f"t = {st.t:.4g} s")
        render(path, model, st.u, cracks=resolve_cracks(model, self._cracks), **kw)
        self.files.append(path.name)
        self._t.append(float(st.t))

    def data(self) -> dict:
        return {"t": np.array(self._t)}

    def get_state(self) -> dict:
        return {"t": np.array(self._t), "files": np.array(self.files, dtype=str)}

    def set_state(self, state: dict) -> None:
        self._t = [float(t) for t in np.asarray(state.get("t", []))]
        self.files = [str(f) for f in np.asarray(state.get("files", []))]

"""VTK output through meshio: VTU files of model states and PVD collections.

A state is written as up to three VTU files, collected in a PVD file as the
parts of one time step (ParaView and ``pyvista.PVDReader`` show them as one
multiblock):

- ``NAME_NNNN.vtu`` (part 0) — the body: the mesh's quad cells outside the
  cavities, point data ``u``, ``v``, ``a`` (3 components, z = 0, for
  ParaView's *Warp By Vector*) evaluated from the approximations at the mesh
  vertices (:meth:`Model.nodal_values`; EFG DOFs are parameters, not
  values), ``sigma_xx``, ``sigma_yy``, ``sigma_xy`` and ``von_mises``
  (σ_zz = ν(σ_xx + σ_yy) in plane strain) averaged over the cells around
  each vertex, cell data ``region`` (0 FE, 1 EFG, 2 interface) and
  ``material`` (index into ``Model.materials``);
- ``NAME_cracks_NNNN.vtu`` (part 1) — the cracks of that moment as
  polylines (line cells, cell data ``crack`` = index in the crack list);
- ``NAME_cavities.vtu`` (part 2) — cavity outlines as closed polylines
  (written once).

Cells with a vertex inside a cavity are left out of the body file (the
approximation is not defined there); the cavity outline shows the true hole.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING
from xml.sax.saxutils import quoteattr

import numpy as np
from numpy import ndarray
from scipy.sparse import csr_matrix

from ..files import check_folder, write_atomically

if TYPE_CHECKING:
    import meshio

    from ..geometry import Cavity, Crack
    from ..model import Model
    from ..solvers.explicit import Explicit, State

REGION_NAMES = {0: "FE", 1: "EFG", 2: "interface"}


# --------------------------------------------------------------------------
# nodal fields
# --------------------------------------------------------------------------


def cavities_of(model: Model) -> list[Cavity]:
    """The model's cavities (a list, possibly empty)."""
    disc = getattr(model, "discontinuities", None)
    return list(disc.cavities) if disc is not None else []


def cracks_of(model: Model) -> list[Crack]:
    """The model's current cracks: ``model.cracks`` if the model has that
    attribute (a crack-growth driver may keep it), else the cracks it was
    built with."""
    cracks = getattr(model, "cracks", None)
    if cracks is not None:
        return list(cracks)
    disc = getattr(model, "discontinuities", None)
    return list(disc.cracks) if disc is not None else []


class NodalFields:
    """Sparse evaluation matrices of a model at its mesh vertices, built
    once: ``fields(u, v, a)`` is then a few sparse products.

    Attributes: ``cells`` (kept cell indices), ``vertices`` (vertex index of
    each output point), ``points`` (2, n), ``connectivity`` (4, ncells) in
    output numbering.
    """

    def __init__(self, model: Model):
        self.model = model
        mesh = model.mesh
        t = mesh.t
        keep = np.ones(mesh.nelements, dtype=bool)
        cavities = cavities_of(model)
        if cavities:
            inside = np.zeros(mesh.nvertices, dtype=bool)
            for cav in cavities:
                inside |= cav.contains(mesh.p)
            keep = ~inside[t].any(axis=0)
        cells = np.nonzero(keep)[0]
        if cells.size == 0:
            raise ValueError("no cell of the mesh lies outside the cavities")
        self.cells = cells
        tk = t[:, cells]
        self.vertices = np.unique(tk)
        renum = np.full(mesh.nvertices, -1, dtype=np.int64)
        renum[self.vertices] = np.arange(self.vertices.size)
        self.connectivity = renum[tk]
        self.points = mesh.p[:, self.vertices]
        # σ: every cell evaluates its four corners; vertices average them
        xs = mesh.p[:, tk].reshape(2, -1)  # corner i of cell j at column i·nc + j
        cs = np.tile(cells, 4)
        vs = renum[tk].ravel()
        self._Px, self._Py = model.gradient_probes(xs, cs)
        self._ns = xs.shape[1]
        mats = model.materials
        self._D = np.array([m.D for m in mats])[model.cell_material[cs]]
        self._nuz = np.array([m.nu if m.plane == "strain" else 0.0
                              for m in mats])[model.cell_material[cs]]
        count = np.bincount(vs, minlength=self.vertices.size).astype(float)
        self._avg = csr_matrix((1.0 / count[vs], (vs, np.arange(vs.size))),
                               shape=(self.vertices.size, vs.size))
        # u: as Model.nodal_values, the approximation in one cell per vertex,
        # a non-FE cell where the vertex has one
        order = cells[np.argsort(model.partition.kind[cells] == 0, kind="stable")[::-1]]
        first = np.full(mesh.nvertices, -1, dtype=np.int64)
        for i in range(4):
            first[t[i, order]] = order
        first = first[self.vertices]
        self._P = model.probes_at(self.points, first)

    def values(self, u: ndarray) -> ndarray:
        """u^h (2, n) at the output vertices."""
        u = np.asarray(u, dtype=float)
        return (self._P @ u).reshape(2, -1)

    def stress(self, u: ndarray) -> tuple[ndarray, ndarray]:
        """(σ (3, n) Voigt, von Mises (n,)) averaged over each vertex's cells."""
        u = np.asarray(u, dtype=float)
        n = self._ns
        gx, gy = (self._Px @ u).reshape(2, n), (self._Py @ u).reshape(2, n)
        eps = np.array([gx[0], gy[1], gy[0] + gx[1]])
        s = np.einsum("nij,jn->in", self._D, eps)
        szz = self._nuz * (s[0] + s[1])
        vm = np.sqrt(0.5 * ((s[0] - s[1]) ** 2 + (s[1] - szz) ** 2 + (szz - s[0]) ** 2)
                     + 3.0 * s[2] ** 2)
        return (self._avg @ s.T).T, self._avg @ vm

    def fields(self, u: ndarray, v: ndarray | None = None, a: ndarray | None = None) -> dict:
        """Point data for a VTU file."""
        z = np.zeros(self.vertices.size)
        out = {}
        for key, val in (("u", u), ("v", v), ("a", a)):
            if val is not None:
                w = self.values(val)
                out[key] = np.c_[w.T, z]
        s, vm = self.stress(u)
        out.update(sigma_xx=s[0], sigma_yy=s[1], sigma_xy=s[2], von_mises=vm)
        for key, val in out.items():
            if not np.all(np.isfinite(val)):
                raise ValueError(f"output field {key!r} has non-finite values")
        return out


def _check_vector(model, name: str, val) -> ndarray | None:
    if val is None:
        return None
    val = np.asarray(val, dtype=float)
    if val.shape != (model.N,):
        raise ValueError(f"{name} must have shape ({model.N},) (the model's DOFs), "
                         f"got {val.shape}")
    return val


def region_edges(model: Model, keep: ndarray) -> ndarray:
    """Mesh facets (2, k) between cells of different kinds, or on the
    boundary of the kept cells."""
    mesh = model.mesh
    f2t = mesh.f2t
    kept = np.zeros(mesh.nelements, dtype=bool)
    kept[keep] = True
    a, b = f2t[0], f2t[1]
    ka = np.where(a >= 0, model.partition.kind[np.maximum(a, 0)], -1)
    kb = np.where(b >= 0, model.partition.kind[np.maximum(b, 0)], -1)
    ina = (a >= 0) & kept[np.maximum(a, 0)]
    inb = (b >= 0) & kept[np.maximum(b, 0)]
    ka = np.where(ina, ka, -1)
    kb = np.where(inb, kb, -1)
    sel = (ka != kb) & (ina | inb)
    return mesh.facets[:, sel]


# --------------------------------------------------------------------------
# meshio meshes
# --------------------------------------------------------------------------


def body_mesh(model: Model, u: ndarray, v: ndarray | None = None, a: ndarray | None = None,
              fields: NodalFields | None = None) -> meshio.Mesh:
    """meshio.Mesh of the body with the nodal fields (see module docstring)."""
    import meshio  # heavy (0.3 s to import): loaded with the first file

    u = _check_vector(model, "u", u)
    v = _check_vector(model, "v", v)
    a = _check_vector(model, "a", a)
    nf = NodalFields(model) if fields is None else fields
    pts = np.c_[nf.points.T, np.zeros(nf.points.shape[1])]
    cell_data = {"region": [model.partition.kind[nf.cells].astype(np.int32)],
                 "material": [model.cell_material[nf.cells].astype(np.int32)]}
    return meshio.Mesh(pts, [("quad", nf.connectivity.T)], point_data=nf.fields(u, v, a),
                       cell_data=cell_data)


def crack_mesh(cracks: Sequence[Crack]) -> meshio.Mesh | None:
    """meshio.Mesh of crack polylines (line cells); None for no cracks."""
    import meshio  # heavy (0.3 s to import): loaded with the first file

    cracks = list(cracks)
    if not cracks:
        return None
    pts, lines, ids, tips = [], [], [], []
    o = 0
    for k, c in enumerate(cracks):
        p = np.asarray(c.points, dtype=float)
        n = p.shape[0]
        pts.append(p)
        lines.append(np.c_[np.arange(o, o + n - 1), np.arange(o + 1, o + n)])
        ids.append(np.full(n - 1, k, dtype=np.int32))
        tip = np.zeros(n, dtype=np.int32)
        if c.tips in ("start", "both"):
            tip[0] = 1
        if c.tips in ("end", "both"):
            tip[-1] = 1
        tips.append(tip)
        o += n
    P = np.concatenate(pts)
    return meshio.Mesh(np.c_[P, np.zeros(len(P))], [("line", np.concatenate(lines))],
                       point_data={"tip": np.concatenate(tips)},
                       cell_data={"crack": [np.concatenate(ids)]})


def cavity_outline(cav: Cavity, n_circle: int = 96) -> list[ndarray]:
    """Closed outlines (k, 2) of a cavity's parts (rectangles, circles)."""
    out = []
    for part in cav.parts():
        if all(hasattr(part, k) for k in ("x0", "y0", "x1", "y1")):
            out.append(np.array([[part.x0, part.y0], [part.x1, part.y0], [part.x1, part.y1],
                                 [part.x0, part.y1]]))
        elif all(hasattr(part, k) for k in ("cx", "cy", "r")):
            th = np.linspace(0, 2 * np.pi, n_circle, endpoint=False)
            out.append(np.c_[part.cx + part.r * np.cos(th), part.cy + part.r * np.sin(th)])
        else:
            raise TypeError(f"cannot draw a cavity of type {type(part).__name__}")
    return out


def cavity_mesh(cavities: Sequence[Cavity]) -> meshio.Mesh | None:
    """meshio.Mesh of cavity outlines (closed line loops); None for none."""
    import meshio  # heavy (0.3 s to import): loaded with the first file

    loops = [loop for cav in cavities for loop in cavity_outline(cav)]
    if not loops:
        return None
    pts, lines, ids = [], [], []
    o = 0
    for k, p in enumerate(loops):
        n = p.shape[0]
        pts.append(p)
        idx = np.arange(o, o + n)
        lines.append(np.c_[idx, np.roll(idx, -1)])
        ids.append(np.full(n, k, dtype=np.int32))
        o += n
    P = np.concatenate(pts)
    return meshio.Mesh(np.c_[P, np.zeros(len(P))], [("line", np.concatenate(lines))],
                       cell_data={"cavity": [np.concatenate(ids)]})


def write_mesh(path: str | Path, mesh: meshio.Mesh) -> Path:
    """Write a meshio.Mesh as VTU, atomically."""
    import meshio  # heavy (0.3 s to import): loaded with the first file

    return write_atomically(path, lambda tmp: meshio.write(tmp, mesh, file_format="vtu"))


def write_pvd(path: str | Path, entries: Sequence[tuple]) -> Path:
    """Write a PVD collection atomically; entries are (time, part, file,
    name) with ``file`` relative to the PVD's folder."""
    rows = "\n".join(
        f'    <DataSet timestep="{t:.12e}" group="" part="{part}" name={quoteattr(name)} '
        f"file={quoteattr(str(f))}/>" for t, part, f, name in entries)
    xml = ('<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1" '
           'byte_order="LittleEndian">\n'
           f"  <Collection>\n{rows}\n  </Collection>\n</VTKFile>\n")
    return write_atomically(path, lambda tmp: Path(tmp).write_text(xml))


# --------------------------------------------------------------------------
# a single state and a series
# --------------------------------------------------------------------------


def resolve_cracks(model: Model, cracks: Sequence[Crack] | None) -> list[Crack]:
    """The crack list to draw now: ``cracks`` None (the model's), a
    zero-argument callable, or a list."""
    if cracks is None:
        return cracks_of(model)
    if callable(cracks):
        return list(cracks())
    return list(cracks)


def write_state(path: str | Path, model: Model, u: ndarray, v: ndarray | None = None,
                a: ndarray | None = None, cracks: Sequence[Crack] | None = None,
                time: float = 0.0) -> Path:
    """Write one state (e.g. a static solution) for ParaView.

    ``path`` names the PVD file (``out/plate.pvd``); beside it go
    ``plate.vtu``, ``plate_cracks.vtu`` (if there are cracks) and
    ``plate_cavities.vtu`` (if there are cavities). ``cracks``: a list, a
    callable returning one, or None for the model's own. Returns the PVD
    path.
    """
    if not isinstance(time, (int, float, np.number)) or isinstance(time, bool) \
            or not np.isfinite(time):
        raise ValueError(f"time must be a finite number (s), got {time!r}")
    path = Path(path)
    if path.suffix != ".pvd":
        path = path.with_suffix(".pvd")
    folder = check_folder(path.parent)
    stem = path.stem
    entries = [(float(time), 0, f"{stem}.vtu", "body")]
    write_mesh(folder / f"{stem}.vtu", body_mesh(model, u, v, a))
    cm = crack_mesh(resolve_cracks(model, cracks))
    if cm is not None:
        write_mesh(folder / f"{stem}_cracks.vtu", cm)
        entries.append((time, 1, f"{stem}_cracks.vtu", "cracks"))
    vm = cavity_mesh(cavities_of(model))
    if vm is not None:
        write_mesh(folder / f"{stem}_cavities.vtu", vm)
        entries.append((time, 2, f"{stem}_cavities.vtu", "cavities"))
    return write_pvd(path, entries)


class VTKSeries:
    """Recorder for :meth:`Explicit.run`: every ``every`` steps a VTU file
    of the body (and of the cracks of that moment), and the PVD collection
    ``folder/NAME.pvd``, rewritten atomically after each output step.

    Parameters
    ----------
    model : the :class:`Model`, or a zero-argument callable returning the
        current one (a crack-growth driver that rebuilds its model).
    folder : output folder (created; checked to be writable at once).
    every : steps between outputs (the first and last steps are written too).
    name : file stem (the recorder's history is ``Result.histories["vtk NAME"]``:
        the output times and steps).
    cracks : None (the model's cracks at each write), a list, or a
        zero-argument callable returning the current list.
    velocities : also write v and a.
    """

    def __init__(self, model: Model | Callable[[], Model], folder: str | Path, every: int = 1,
                 name: str = "state", cracks: Sequence[Crack] | None = None,
                 velocities: bool = True):
        if int(every) != every or every < 1:
            raise ValueError(f"every must be a positive integer, got {every}")
        if not name or "/" in name or os.sep in name:
            raise ValueError(f"name must be a plain file stem, got {name!r}")
        self.every = int(every)
        self.name = f"vtk {name}"  # the key of its history in Result.histories
        self.stem = name
        self.folder = check_folder(folder)
        self._model = model
        self._cracks = cracks
        self.velocities = bool(velocities)
        self.entries: list = []
        self._steps: list = []
        self._fields: NodalFields | None = None
        self._key = None
        self._cavities_written = False

    @property
    def model(self) -> Model:
        """The current model (the factory's answer if one was given)."""
        return self._model() if callable(self._model) else self._model

    @property
    def pvd(self) -> Path:
        return self.folder / f"{self.stem}.pvd"

    def start(self, solver: Explicit) -> None:
        self.entries, self._steps = [], []

    def _nodal_fields(self, model, cracks) -> NodalFields:
        key = tuple(np.asarray(c.points).tobytes() for c in cracks)
        if self._fields is None or self._fields.model is not model or key != self._key:
            self._fields = NodalFields(model)  # a new model or new cracks: new matrices
            self._key = key
        return self._fields

    def record(self, solver: Explicit, st: State) -> None:
        model = self.model
        cracks = resolve_cracks(model, self._cracks)
        k = len(self._steps)
        t = float(st.t)
        nf = self._nodal_fields(model, cracks)
        va = (st.v, st.a) if self.velocities else (None, None)
        body = f"{self.stem}_{k:04d}.vtu"
        write_mesh(self.folder / body, body_mesh(model, st.u, *va, fields=nf))
        new = [(t, 0, body, "body")]
        cm = crack_mesh(cracks)
        if cm is not None:
            f = f"{self.stem}_cracks_{k:04d}.vtu"
            write_mesh(self.folder / f, cm)
            new.append((t, 1, f, "cracks"))
        cavities = cavities_of(model)
        if cavities:
            f = f"{self.stem}_cavities.vtu"
            if not self._cavities_written:
                write_mesh(self.folder / f, cavity_mesh(cavities))
                self._cavities_written = True
            new.append((t, 2, f, "cavities"))
        self.entries.extend(new)
        self._steps.append(int(st.step))
        write_pvd(self.pvd, self.entries)

    def data(self) -> dict:
        times = sorted({e[0] for e in self.entries})
        return {"t": np.array(times), "step": np.array(self._steps)}

    # checkpoints: the PVD entries are restored, files already written stay
    def get_state(self) -> dict:
        t = np.array([e[0] for e in self.entries])
        part = np.array([e[1] for e in self.entries], dtype=np.int64)
        return {"t": t, "part": part, "files": np.array([e[2] for e in self.entries], dtype=str),
                "steps": np.array(self._steps, dtype=np.int64)}

    def set_state(self, state: dict) -> None:
        names = {0: "body", 1: "cracks", 2: "cavities"}
        t = np.asarray(state.get("t", []), dtype=float)
        part = np.asarray(state.get("part", []), dtype=np.int64)
        files = np.asarray(state.get("files", []), dtype=str)
        self.entries = [(float(a), int(b), str(c), names[int(b)])
                        for a, b, c in zip(t, part, files)]
        self._steps = [int(s) for s in np.asarray(state.get("steps", []))]
        self._cavities_written = False


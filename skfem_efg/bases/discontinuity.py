"""Cracks and cavities inside an EFG basis: visibility (S2.57–S2.58),
cavity points and nodes, crack-tip enrichment and its blending
(S2.59–S2.63).

Built only when a model has cracks or cavities: a basis without them never
imports this module or :mod:`skfem_efg.geometry`.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np
from numpy import ndarray

from ..checks import real_number
from ..geometry import Cavity, Crack, crack_segment_table, cracks_overlap
from ..partition import find_cells, on_boundary
from .nodes import GroupMask
from .visibility import crack_factors

ENRICHMENT_RAMPS = ("linear", "quintic")  # blend of the enriched basis from r₁ to r₂


class Discontinuities:
    """The cracks, cavities and tip enrichment seen by an EFG basis.

    cracks : :class:`~skfem_efg.geometry.Crack` list; cavities :
    :class:`~skfem_efg.geometry.Cavity` list; enrich : None, "sqrt-r"
    (the seed's [1, x, y, √r]; best with diffraction and d_max 3.5, yet K
    1–3 % low under load: one radial term cannot open the faces, see
    docs/theory.md) or "fleming" (7 terms, spans the Williams field) inside
    r₂ of every tip, blended with the linear basis between r₁ and r₂ by ``ramp``
    ("linear" or "quintic"); enrich_radius : (r₁, r₂) (default r₁ = r₂/2,
    r₂ = twice the largest support half-width near the tip, set by the
    basis); criterion : "diffraction" (default) or "visibility" weights at
    cracks; power : λ of the diffraction factor; cavity_criterion : "auto"
    (cut weights only at cavities narrower than twice the support reach),
    "visibility" or "none".
    """

    def __init__(self, cracks: Sequence[Crack] = (), cavities: Sequence[Cavity] = (),
                 enrich: str | None = None,
                 enrich_radius: tuple[float, float] | None = None, ramp: str = "quintic",
                 criterion: str = "diffraction", power: float = 2.0,
                 cavity_criterion: str = "auto"):
        self.cracks = list(cracks)
        self.cavities = list(cavities)
        for c in self.cracks:
            if not isinstance(c, Crack):
                raise ValueError(f"cracks must be Crack objects, got {type(c).__name__}")
        for c in self.cavities:
            if not isinstance(c, Cavity):
                raise ValueError(f"cavities must be Cavity objects, got {type(c).__name__}")
        names = [c.name for c in self.cracks]
        twice = next((n for n in names if names.count(n) > 1), None)
        if twice is not None:
            where = [i for i, n in enumerate(names) if n == twice]
            raise ValueError(f"cracks {where} are all named {twice!r}: give each crack a name "
                             f"of its own (Crack(points, tips, name=...)); crack updates, "
                             f"growth and SIF records tell cracks apart by name")
        for i in range(len(self.cracks)):
            for j in range(i + 1, len(self.cracks)):
                if cracks_overlap(self.cracks[i], self.cracks[j]):
                    raise ValueError(f"cracks {self.cracks[i].name!r} and "
                                     f"{self.cracks[j].name!r} overlap")
        if enrich not in (None, "sqrt-r", "fleming"):
            raise ValueError(f"enrich must be None, 'sqrt-r' or 'fleming', got {enrich!r}")
        if ramp not in ENRICHMENT_RAMPS:
            raise ValueError(f"enrichment ramp must be one of {ENRICHMENT_RAMPS}, got {ramp!r}")
        if enrich_radius is not None:
            r1, r2 = (real_number(v, "enrich_radius") for v in enrich_radius)
            if not (0 <= r1 < r2):
                raise ValueError(f"enrich_radius needs 0 <= r1 < r2, got {enrich_radius}")
        if criterion not in ("visibility", "diffraction"):
            raise ValueError(f"criterion must be 'visibility' or 'diffraction', got "
                             f"{criterion!r}")
        if not real_number(power, "the diffraction power") >= 1:
            raise ValueError(f"the diffraction power must be >= 1, got {power}")
        self.criterion = criterion
        self.power = float(power)
        if cavity_criterion not in ("auto", "visibility", "none"):
            raise ValueError(f"cavity_criterion must be 'auto', 'visibility' or 'none', got "
                             f"{cavity_criterion!r}")
        self.cavity_criterion = cavity_criterion
        self.enrich = enrich
        self.enrich_radius = enrich_radius
        self.ramp = ramp
        self.table = crack_segment_table(self.cracks) if self.cracks else np.zeros((0, 6))
        tips = [(p, d) for c in self.cracks for p, d in c.tip_points]
        self.tips = (np.array([[p[0], p[1], np.arctan2(d[1], d[0])] for p, d in tips])
                     if tips else np.zeros((0, 3)))
        # each tip's vertices, walking from the tip along its crack
        self._paths = [c.points[::-1] if w == "end" else c.points
                       for c in self.cracks for w in ("start", "end")
                       if c.tips in (w, "both")]

    def check_meets(self, mesh, cells: ndarray) -> None:
        """Every crack cuts one of ``cells`` or has a vertex in one, every
        cavity holds a point of one or crosses one (ValueError naming it
        otherwise): one that misses the cells (mistyped coordinates,
        another unit) would silently change nothing."""
        from .cavitycells import cells_cut_by
        from .cutcells import cells_cut

        mine = np.zeros(mesh.nelements, dtype=bool)
        mine[cells] = True
        for c in self.cracks:
            at = find_cells(mesh, c.points.T)
            if mine[at[at >= 0]].any() or cells_cut(mesh, cells, crack_segment_table([c])).size:
                continue
            lo, hi = c.points.min(axis=0), c.points.max(axis=0)
            raise ValueError(f"crack {c.name!r} (x {lo[0]:.6g} … {hi[0]:.6g}, y {lo[1]:.6g} … "
                             f"{hi[1]:.6g}) meets none of the basis's cells")
        verts = mesh.p[:, np.unique(mesh.t[:, cells])]
        for k, cav in enumerate(self.cavities):
            if cav.contains(verts).any() or cells_cut_by(mesh, cells, [cav]).size:
                continue
            centres = np.array([p.inner_point() for p in cav.parts()]).T
            at = find_cells(mesh, centres)
            if mine[at[at >= 0]].any():
                continue
            b = cav.box()
            raise ValueError(f"cavity {k} ({type(cav).__name__}, box x {b[0]:.6g} … {b[2]:.6g}, "
                             f"y {b[1]:.6g} … {b[3]:.6g}) meets none of the cells")

    def check_tips(self, mesh) -> None:
        """No crack tip lies on the boundary of ``mesh`` (or outside):
        diffraction would join the faces round such a tip, closing the
        crack's mouth; ValueError naming the crack and the tip."""
        for c in self.cracks:
            ends = [w for w in ("start", "end") if c.tips in (w, "both")]  # tip_points' order
            if not ends:
                continue
            xy = np.array([p for p, _ in c.tip_points])
            bad = on_boundary(mesh, xy.T)
            for w, p, b in zip(ends, xy, bad):
                if b:
                    keep = {"both": ("end" if w == "start" else "start"), "start": "none",
                            "end": "none"}[c.tips]
                    raise ValueError(f"crack {c.name!r}: its {w} tip at ({p[0]:.6g}, "
                                     f"{p[1]:.6g}) lies on the body's boundary or outside; a "
                                     f"crack's mouth is not a tip (the faces would be joined "
                                     f"round it): give tips={keep!r}")

    def _cut_nodes(self, cav: Cavity, reach: float, nvertices: int, cloud=None):
        """Which nodes' weights the cavity cuts: (nvertices,) bool, or None
        for all of them, or False for none. Always all with "visibility",
        none with "none"; with "auto" the nodes whose support reaches across
        one of its parts (:meth:`NodeCloud.spans`; without the node cloud:
        all when a part is narrower than twice ``reach``, the largest
        support, else none). Cutting the weights of a node that cannot see
        across a convex hole only adds shadow-line jumps to its function
        (hole stress concentration 3.25 instead of 2.99); a support that
        reaches across must not couple the two sides."""
        if self.cavity_criterion == "visibility":
            return None
        if self.cavity_criterion == "none":
            return False
        boxes = [p.box() for p in cav.parts()]
        if cloud is None:
            return None if any(float(min(b[2] - b[0], b[3] - b[1])) < 2.0 * reach
                               for b in boxes) else False
        across = np.zeros(cloud.x.shape[0], dtype=bool)
        for b in boxes:
            across |= cloud.spans(b)
        if not across.any():
            return False
        out = np.zeros(nvertices, dtype=bool)
        out[cloud.index] = across
        return out

    # --------------------------------------------------------------
    def inside_cavity(self, x: ndarray) -> ndarray:
        """(…) True for points x (2, …) inside any cavity."""
        out = np.zeros(x.shape[1:], dtype=bool)
        for c in self.cavities:
            out |= c.contains(x)
        return out

    def active(self, xq: ndarray) -> ndarray:
        """(ng, nq) False at quadrature points inside cavities."""
        return ~self.inside_cavity(np.moveaxis(xq, -1, 0))

    def mask_fn(self, coords: ndarray, reach: float, cloud=None
                ) -> Callable[[ndarray, ndarray], GroupMask]:
        """Visibility of nodes (global indices into ``coords`` (nvertices, 2))
        from points, as the ``mask_fn`` of :meth:`NodeCloud.evaluate`;
        ``reach`` (m): the largest support. With the node ``cloud`` a
        cavity cuts the weights of the nodes whose supports reach across
        it (:meth:`_cut_nodes`)."""
        table = self.table
        seg_lo = np.minimum(table[:, 0:2], table[:, 2:4]) if table.size else np.zeros((0, 2))
        seg_hi = np.maximum(table[:, 0:2], table[:, 2:4]) if table.size else np.zeros((0, 2))
        cav_boxes = [c.box() for c in self.cavities]
        cav_cuts = [self._cut_nodes(c, reach, coords.shape[0], cloud) for c in self.cavities]

        def fn(gnbr: ndarray, xq: ndarray):
            ng, nmax, nq = xq.shape[0], gnbr.shape[1], xq.shape[1]
            lo = xq.min(axis=1) - reach
            hi = xq.max(axis=1) + reach
            # segments that can lie between a group's points and its nodes
            over = (((lo[:, None, :] <= seg_hi[None]) & (hi[:, None, :] >= seg_lo[None])
                     ).all(axis=2) if table.size else np.zeros((ng, 0), dtype=bool))
            sel = over.any(axis=1)
            cuts = [(cav, box, cut) for cav, box, cut in zip(self.cavities, cav_boxes, cav_cuts)
                    if cut is not False]
            near_cav = [((lo <= box[2:]) & (hi >= box[:2])).all(axis=1) for _, box, _ in cuts]
            for near in near_cav:
                sel |= near
            rows = np.full(ng, -1, dtype=np.int64)  # only groups near a crack or cavity
            g = np.nonzero(sel)[0]
            rows[g] = np.arange(g.size)
            if table.size:
                vals = crack_factors(coords, np.ascontiguousarray(xq[g]), gnbr[g], table,
                                     over[g], self.power, self.criterion == "diffraction")
            else:
                vals = np.zeros((3, g.size, nmax, nq))
                vals[0] = 1.0
            for (cav, _, which), near in zip(cuts, near_cav):
                r = rows[near]
                if r.size:
                    nb = gnbr[near]
                    p = np.moveaxis(coords[np.maximum(nb, 0)], -1, 0)[:, :, :, None]
                    q = np.moveaxis(xq[near], -1, 0)[:, :, None, :]
                    b = cav.blocks(np.broadcast_to(p, (2,) + nb.shape + (nq,)),
                                   np.broadcast_to(q, (2,) + nb.shape + (nq,)))
                    if which is not None:  # only the nodes that reach across
                        b &= (which[np.maximum(nb, 0)] & (nb >= 0))[:, :, None]
                    vals[:, r] *= ~b
            return GroupMask(rows, vals)

        return fn

    # --------------------------------------------------------------
    def radius(self, support: float) -> tuple[float, float]:
        """(r₁, r₂) of the enrichment blend, by default r₂ = 2·support (the
        largest support half-width near the tip), r₁ = r₂/2."""
        if self.enrich_radius is not None:
            return self.enrich_radius
        r2 = 2.0 * support
        return 0.5 * r2, r2

    def tip_table(self, reach: float | None = None) -> ndarray:
        """(ntips, w) tip data for the enriched MLS kernels: (x_t, y_t, α),
        and where a crack kinks within ``reach`` (m; None: anywhere) of
        its tip, its path: n, then per vertex k = 1 … n behind the tip
        (d_k, u_k, v_k, ψ_k): distance to the tip, coordinates in the tip
        frame (x₁ along the crack) and the angle unwrapped from ψ₁ = π
        (zero padded to w = 4 + 4 n_max; the path stops at the first
        vertex beyond ``reach`` or where the distance stops growing). With
        only straight paths w = 3: the kernels keep Fleming's θ = atan2."""
        rows = []
        for (x, y, a), pts in zip(self.tips, self._paths):
            ca, sa = np.cos(a), np.sin(a)
            e = pts[1:] - pts[0]
            u = ca * e[:, 0] + sa * e[:, 1]
            v = -sa * e[:, 0] + ca * e[:, 1]
            d = np.hypot(e[:, 0], e[:, 1])
            u[0], v[0] = -d[0], 0.0  # the last segment: exactly behind the tip
            n = 1
            while n < d.size and d[n] > d[n - 1] and (reach is None or d[n - 1] < reach):
                n += 1
            psi = np.empty(n)
            psi[0] = np.pi
            for k in range(1, n):
                step = np.arctan2(v[k], u[k]) - psi[k - 1]
                psi[k] = psi[k - 1] + step - 2 * np.pi * np.round(step / (2 * np.pi))
            rows.append(np.concatenate([[x, y, a, n], np.column_stack(
                [d[:n], u[:n], v[:n], psi]).ravel()]))
        width = max([r.size for r in rows if r[3] >= 2], default=3)
        out = np.zeros((len(rows), width))
        for i, r in enumerate(rows):
            out[i, :min(width, r.size)] = r[:width]
        return out

    def nearest_tip(self, xq: ndarray, reach: float | None = None
                    ) -> tuple[ndarray, ndarray, ndarray]:
        """Distance r (ng, nq), its gradient (2, ng, nq) and the tip data
        of the nearest tip: (x_t, y_t, angle) (ng, nq, 3), or with
        ``reach`` (m) the rows of :meth:`tip_table` (ng, nq, w)."""
        d = xq[..., None, :] - self.tips[None, None, :, :2]  # (ng, nq, ntips, 2)
        r_all = np.hypot(d[..., 0], d[..., 1])
        k = r_all.argmin(axis=-1)
        r = np.take_along_axis(r_all, k[..., None], -1)[..., 0]
        e = np.take_along_axis(d, k[..., None, None], -2)[..., 0, :]
        with np.errstate(invalid="ignore", divide="ignore"):
            grad = np.where(r[None] > 0, np.moveaxis(e, -1, 0) / r[None], 0.0)
        return r, grad, (self.tips if reach is None else self.tip_table(reach))[k]

    def ramp_of(self, r: ndarray, r1: float, r2: float) -> tuple[ndarray, ndarray]:
        """R(r) and dR/dr: 1 inside r₁, 0 beyond r₂ (S2.61)."""
        xi = np.clip((r - r1) / (r2 - r1), 0.0, 1.0)
        inside = (r > r1) & (r < r2)
        if self.ramp == "linear":
            return 1.0 - xi, np.where(inside, -1.0 / (r2 - r1), 0.0)
        R = 1.0 - 10 * xi**3 + 15 * xi**4 - 6 * xi**5
        dR = np.where(inside, (-30 * xi**2 + 60 * xi**3 - 30 * xi**4) / (r2 - r1), 0.0)
        return R, dR

"""Interaction integral → K_I, K_II, static and dynamic (REFERENCES §6;
S3.49–S3.57).

Domain form on the seed's crack-aligned square of side 2d (S3.9.2), in the
crack-tip frame, with q = 1 at the tip falling smoothly to 0 on the
square's sides, evaluated at the same Gauss points as the stiffness:

    I = ∫_A [σ_ij u^a_i,1 + σ^a_ij u_i,1 − (σ_kl ε^a_kl + ρu̇_k u̇^a_k) δ_1j] q_,j dA
      + ∫_A ρ(ü_i u^a_i,1 + ü^a_i u_i,1 − u̇_i u̇^a_i,1 − u̇^a_i u̇_i,1) q dA.

Static: only the first line without ρ; a stationary crack under dynamic
load adds ρü_i u^a_i,1 q (static auxiliary fields); a running crack uses
the moving-crack auxiliary fields of its speed. K_I = E'I⁽¹⁾/2 (static
auxiliary fields) or I⁽¹⁾μc_s²D/(v²α_d) (moving). For a short last segment
(a_s < d) the square is shifted back so that 95 % of the segment lies
inside.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING
from weakref import WeakKeyDictionary

import numpy as np
from numpy import ndarray

from ..bases.nodes import nodal_spacing
from ..partition import find_cells
from .fields import moving_crack_fields, speed_factors, williams_gradient
from .jdomain import (
    SLOW,
    DomainPoints,
    IntegralGeometry,
    Samples,
    SelectedPoints,
    TipFunctional,
    counted_points,
)

if TYPE_CHECKING:
    from ..geometry import Crack
    from ..materials import Elastic
    from ..model import Model


@dataclass
class Domain:
    """The square: tip (2,), crack direction angle (rad), half side d,
    centre offset c₁ along the crack (0 when centred on the tip)."""

    tip: ndarray
    angle: float
    d: float
    c1: float = 0.0

    @property
    def rotation(self) -> ndarray:
        c, s = np.cos(self.angle), np.sin(self.angle)
        return np.array([[c, s], [-s, c]])

    def local(self, x: ndarray) -> ndarray:
        """Crack-tip coordinates of points x (2, n)."""
        return self.rotation @ (x - self.tip[:, None])

    def corners(self) -> ndarray:
        """(2, 8) corners and edge midpoints of the square, global."""
        d, c1 = self.d, self.c1
        loc = np.array([[c1 - d, c1, c1 + d, c1 + d, c1 + d, c1, c1 - d, c1 - d],
                        [-d, -d, -d, 0, d, d, d, 0]])
        return self.tip[:, None] + self.rotation.T @ loc

    plateau: float = 0.0
    smooth: bool = True

    def q(self, xl: ndarray):
        """q and ∇q (local) at local points (2, n): q = q₁(x₁) q₂(x₂), 1 on
        an inner box around the tip (``plateau`` of the way to each side),
        falling to 0 on the sides by a C¹ smoothstep (``smooth``) or
        linearly. ∇q vanishes near the singular tip, and the smooth fall
        keeps the quadrature error small in cells the square's kinks cut."""
        d, c1, f = self.d, self.c1, self.plateau
        lo, hi = c1 - d, c1 + d  # tip at x₁ = 0, lo < 0 < hi
        x1, x2 = xl

        def fall(t, width):
            """(g, dg/dt) for t = distance past the plateau, g from 1 to 0."""
            s = np.clip(t / width, 0.0, 1.0)
            if self.smooth:
                return 1 - 3 * s**2 + 2 * s**3, np.where((s > 0) & (s < 1),
                                                        (-6 * s + 6 * s**2) / width, 0.0)
            return 1 - s, np.where((s > 0) & (s < 1), -1.0 / width, 0.0)

        il, ir = f * lo, f * hi
        gl, dgl = fall(il - x1, il - lo)
        gr, dgr = fall(x1 - ir, hi - ir)
        q1 = np.where(x1 < il, gl, gr)
        dq1 = np.where(x1 < il, -dgl, dgr)
        g2, dg2 = fall(np.abs(x2) - f * d, d - f * d)
        q2 = g2
        dq2 = np.sign(x2) * dg2
        inside = (x1 > lo) & (x1 < hi) & (np.abs(x2) < d)
        q1, q2 = np.where(inside, q1, 0.0), np.where(inside, q2, 0.0)
        dq = np.array([np.where(inside, dq1 * q2, 0.0), np.where(inside, q1 * dq2, 0.0)])
        return q1 * q2, dq


def domain_for(crack: Crack, which: str, d: float) -> Domain:
    """The seed's square for the tip at ``which`` end ("start" or "end")."""
    p = crack.points
    tip, prev = (p[-1], p[-2]) if which == "end" else (p[0], p[1])
    e = tip - prev
    a_s = float(np.hypot(*e))
    c1 = 0.0 if a_s >= d else d - 0.95 * a_s
    return Domain(np.array(tip, dtype=float), float(np.arctan2(e[1], e[0])), float(d), c1)


def interaction_integrals(dom: Domain, smp: Samples, material: Elastic,
                          speed: float = 0.0) -> ndarray:
    """(I⁽¹⁾, I⁽²⁾) for unit auxiliary K_I and K_II (REFERENCES §6, S3.56–S3.57):

        I = ∫_A [σ_ij u^a_i,1 + σ^a_ij u_i,1 − (σ_kl ε^a_kl + ρ u̇_k u̇^a_k) δ_1j] q_,j dA
          + ∫_A ρ (ü_i u^a_i,1 + ü^a_i u_i,1 − u̇_i u̇^a_i,1 − u̇^a_i u̇_i,1) q dA,

    the cross term of the dynamic J of (actual + auxiliary), in the tip
    frame. Auxiliary fields: Williams' (u̇^a = ü^a = 0) for a stationary
    tip, the steady moving-crack fields with u̇^a = −v u^a_,1 and
    ü^a = v² u^a_,11 for a tip running at ``speed`` v. Without u̇, ü in
    the samples only the static terms remain. ``material`` is the tip's:
    the domain must be homogeneous (:class:`~.jdomain.IntegralGeometry`)."""
    return IntegralGeometry(dom, smp.x, smp.w, material, speed).integrals(smp)


#: Gauss points per contact piece of the faces' term (in √r)
FACE_GAUSS = 8


def face_integrals(dom: Domain, faces: tuple, material: Elastic, stress,
                   speed: float = 0.0) -> ndarray:
    """The crack faces' part of (I⁽¹⁾, I⁽²⁾) where they touch: the domain
    form's −∫_faces t·u^a_,1 q ds on both faces, t = σ·m the traction of
    the field itself (m = ∓n the outward normal of the + and − side, σ
    from ``stress(x)`` at x ± εn). ``faces`` = (ends (k, 2, 2) of the face
    pieces that touch, unit normals (k, 2) pointing to the + side); each
    piece with ``FACE_GAUSS`` points in √r (r from the tip: u^a_,1 ~
    1/√r). (The auxiliary faces carry no traction.)"""
    ends, nrm = (np.asarray(a, dtype=float) for a in faces)
    out = np.zeros(2)
    if not ends.shape[0]:
        return out
    g, gw = np.polynomial.legendre.leggauss(FACE_GAUSS)
    g, gw = 0.5 * (g + 1.0), 0.5 * gw
    r_end = np.hypot(*(ends - dom.tip).transpose(2, 0, 1))  # (k, 2)
    near = np.argmin(r_end, axis=1)
    k = np.arange(ends.shape[0])
    e0, e1 = ends[k, near], ends[k, 1 - near]
    length = np.hypot(*(e1 - e0).T)
    # s along the piece from e0; √r-spaced points when the piece points at
    # the tip (r ≈ s + r0), else plain Gauss
    r0 = r_end.min(axis=1)
    rho = np.sqrt(r0)[:, None] + (np.sqrt(r0 + length) - np.sqrt(r0))[:, None] * g[None]
    sl = rho ** 2 - r0[:, None]
    ds = 2 * rho * (np.sqrt(r0 + length) - np.sqrt(r0))[:, None] * gw[None]
    pts = e0[:, None] + (sl / np.maximum(length, 1e-300)[:, None])[..., None] * (e1 - e0)[:, None]
    eps = 1e-6 * dom.d
    nn = np.repeat(nrm.T, FACE_GAUSS, axis=1)
    for sign in (1.0, -1.0):
        xs = (pts + sign * eps * nrm[:, None]).reshape(-1, 2).T
        xl = dom.local(xs)
        qv, _ = dom.q(xl)
        if speed > SLOW * material.c_s:
            _, Ga_all, _ = moving_crack_fields(xl[0], xl[1], speed, material)
            grads = [Ga_all[0], Ga_all[1]]
        else:
            rr, th = np.hypot(xl[0], xl[1]), np.arctan2(xl[1], xl[0])
            grads = [williams_gradient(rr, th, KI, KII, material.mu, material.kappa)
                     for KI, KII in ((1.0, 0.0), (0.0, 1.0))]
        sv = stress(xs)
        tg = -sign * np.array([sv[0] * nn[0] + sv[2] * nn[1], sv[2] * nn[0] + sv[1] * nn[1]])
        tl = (dom.rotation @ tg) * (ds.ravel() * (qv != 0))
        for mode, Ga in enumerate(grads):
            out[mode] -= float(np.sum(qv * (tl[0] * Ga[0, 0] + tl[1] * Ga[1, 0])))
    return out


def sif_from_integrals(I: ndarray, material: Elastic, speed: float = 0.0) -> tuple[float, float]:
    """K_I, K_II from unit-auxiliary interaction integrals: E'I/2 for a
    stationary tip, I⁽¹⁾μc_s²D/(v²α_d), I⁽²⁾μc_s²D/(v²α_s) at speed v."""
    if speed > SLOW * material.c_s:
        ad, as_, D = speed_factors(speed, material)
        f = material.mu * material.c_s**2 * D / speed**2
        return float(I[0] * f / ad), float(I[1] * f / as_)
    return 0.5 * material.E_prime * float(I[0]), 0.5 * material.E_prime * float(I[1])


def _same_crack(a: Crack, b: Crack) -> bool:
    return (a.name == b.name and a.tips == b.tips and a.points.shape == b.points.shape
            and np.array_equal(a.points, b.points))


def as_crack(model: Model, crack: Crack | str, what: str = "crack") -> Crack:
    """``crack`` itself, or the model's crack of that name; ValueError
    naming ``what`` for anything else."""
    if isinstance(crack, str):
        named = [c for c in model.cracks if c.name == crack]
        if not named:
            raise ValueError(f"{what}: no crack named {crack!r}; the model's cracks are "
                             f"{[c.name for c in model.cracks]}")
        return named[0]
    if not (hasattr(crack, "points") and hasattr(crack, "tips") and hasattr(crack, "name")):
        raise ValueError(f"{what} must be a Crack (or a crack's name), got "
                         f"{type(crack).__name__}")
    return crack


def model_crack(model: Model, crack: Crack) -> Crack:
    """The crack of ``model`` that ``crack`` is (the same object, or the
    same name, tips and points); ValueError naming it and the model's
    cracks otherwise (a crack of another model, or one grown or moved
    since: pass one of ``model.cracks``)."""
    cracks = model.cracks
    for c in cracks:
        if c is crack or _same_crack(c, crack):
            return c
    names = [c.name for c in cracks]
    if crack.name in names:
        raise ValueError(f"crack {crack.name!r} is not the model's crack of that name (their "
                         f"points or tips differ: grown or moved since?); pass one of "
                         f"model.cracks {names}")
    raise ValueError(f"crack {crack.name!r} is not in the model; its cracks are {names}")


def _meets(dom: Domain, cavity) -> bool:
    """Whether a convex cavity meets the open square of ``dom``: a side
    or a corner of the square in it, or the cavity inside the square."""
    ring = dom.corners()
    ends = np.roll(ring, -1, axis=1)
    if np.any(cavity.blocks(ring, ends)) or np.any(cavity.contains(ring)):
        return True
    xl = dom.local(np.asarray(cavity.inner_point(), dtype=float)[:, None])[:, 0]
    return bool(abs(xl[0] - dom.c1) < dom.d and abs(xl[1]) < dom.d)


#: the default J-domain half side, in nodal spacings at the tip (chosen by
#: measurement: docs/theory.md, "The J-domain")
D_SPACINGS = 3.0
#: the seed's J-domain half side, in nodal spacings (S3.9.2; its scenes use it)
SEED_D_SPACINGS = 1.5
#: the least the default shrinks to where the body, a cavity, another crack
#: or another material leaves less room round the tip (nodal spacings)
D_MIN_SPACINGS = 1.0


def spacing_at(model: Model, point) -> float:
    """The nodal spacing (m) at the mesh node nearest ``point`` (2,)."""
    p = model.mesh.p
    k = int(np.argmin(np.hypot(p[0] - point[0], p[1] - point[1])))
    return float(nodal_spacing(model.mesh)[:, k].max())


def _room_problem(model: Model, crack: Crack, own: Crack, which: str, d: float,
                  others: Sequence[Crack]) -> str | None:
    """Why the square of half side d round the tip does not fit (None when
    it does): it leaves the body, enters a cavity, reaches another crack
    (of the model or ``others``) or spans two materials."""
    dom = domain_for(crack, which, d)
    corners = dom.corners()
    outside = find_cells(model.mesh, corners) < 0
    if outside.any():
        return (f"leaves the body near ({corners[0, outside][0]:.4g}, "
                f"{corners[1, outside][0]:.4g})")
    disc = getattr(model, "discontinuities", None)
    if disc is not None and any(_meets(dom, part) for cav in disc.cavities
                                for part in cav.parts()):
        return "enters a cavity"
    for other in [*others, *model.cracks]:
        if other is crack or other is own or _same_crack(other, own):
            continue
        xl = dom.local(other.points.T)
        seg = np.linspace(0, 1, 65)
        pts = (xl[:, :-1, None] + (xl[:, 1:, None] - xl[:, :-1, None]) * seg).reshape(2, -1)
        if ((pts[0] > dom.c1 - d) & (pts[0] < dom.c1 + d) & (np.abs(pts[1]) < d)).any():
            return f"reaches crack {other.name!r}"
    if len(model.materials) > 1:  # the cells under a 9 × 9 grid of the square
        g = np.linspace(-1, 1, 9) * (1 - 1e-9)
        loc = np.array(np.meshgrid(dom.c1 + d * g, d * g)).reshape(2, -1)
        cells = find_cells(model.mesh, dom.tip[:, None] + dom.rotation.T @ loc)
        mats = np.unique(model.cell_material[cells[cells >= 0]])
        if mats.size > 1:
            return f"spans materials {mats.tolist()}"
    return None


def default_domain(model: Model, crack: Crack, which: str = "end",
                   others: Sequence[Crack] = ()) -> float:
    """The default J-domain half side d (m) at a tip: ``D_SPACINGS`` nodal
    spacings at the tip, or where the square would leave the body, enter a
    cavity, reach another crack or span two materials, the largest d that
    fits (to 1 %), down to ``D_MIN_SPACINGS`` spacings; ValueError naming
    the tip and the reason when not even that fits."""
    own = model_crack(model, crack)
    tip = crack.points[-1] if which == "end" else crack.points[0]
    h = spacing_at(model, tip)
    d = D_SPACINGS * h
    if _room_problem(model, crack, own, which, d, others) is None:
        return d
    lo = D_MIN_SPACINGS * h
    why = _room_problem(model, crack, own, which, lo, others)
    if why is not None:
        raise ValueError(f"the J-domain of crack {crack.name!r} ({which} tip at ({tip[0]:.4g}, "
                         f"{tip[1]:.4g})) {why} even at d = {lo:.4g} ({D_MIN_SPACINGS:g} nodal "
                         f"spacing): the tip has no room for the interaction integral; give d")
    hi = d
    while hi - lo > 0.01 * lo:
        mid = 0.5 * (lo + hi)
        if _room_problem(model, crack, own, which, mid, others) is None:
            lo = mid
        else:
            hi = mid
    return lo


def stress_intensity(model: Model, u: ndarray, crack: Crack, which: str = "end",
                     d: float | None = None, others: Sequence[Crack] = (),
                     velocity: ndarray | None = None,
                     acceleration: ndarray | None = None,
                     speed: float = 0.0, faces: tuple | None = None) -> tuple[float, float]:
    """(K_I, K_II) at one tip of ``crack`` from the interaction integral on
    the seed's square of half side d (m; default :func:`default_domain`:
    3 nodal spacings at the tip, less where there is less room). Static
    with u alone; dynamic with the DOF vectors ``velocity`` and
    ``acceleration`` (inertia terms), for a tip running at ``speed`` (m/s,
    moving-crack auxiliary fields) or stationary (0). ValueError when
    ``crack`` is not one of ``model.cracks`` (:func:`model_crack`), a DOF
    vector is not of the model's size, or the
    square holds no integration point, leaves the body, enters a cavity,
    reaches another crack (of the model or ``others``) or spans two
    materials. ``faces``: the face pieces that touch, (ends (k, 2, 2),
    normals (k, 2)) as :meth:`~skfem_efg.solvers.contact.Contact.closed_pieces`
    gives them (:func:`face_integrals`; a closed crack then reads K_I ≈ 0)."""
    crack = as_crack(model, crack)
    others = [as_crack(model, o, "others") for o in others]
    if (velocity is None) != (acceleration is None):
        raise ValueError("give both velocity and acceleration (a dynamic state) or neither")
    if not (np.isfinite(speed) and speed >= 0):
        raise ValueError(f"crack speed must be finite and >= 0, got {speed}")
    if which not in ("start", "end"):
        raise ValueError(f"which must be 'start' or 'end', got {which!r}")
    if which == "end" and crack.tips not in ("end", "both") or \
            which == "start" and crack.tips not in ("start", "both"):
        raise ValueError(f"crack {crack.name!r} has no tip at its {which}")
    for name, vec in (("u", u), ("velocity", velocity), ("acceleration", acceleration)):
        if vec is not None and np.shape(vec) != (model.N,):
            raise ValueError(f"{name} must be a DOF vector of shape ({model.N},), got shape "
                             f"{np.shape(vec)}")
    tip = check_domain(model, crack, which, d, others)
    I = tip.integrals(u, velocity, acceleration, speed)
    if faces is not None:
        I = I + face_integrals(tip.dom, faces, tip.material, lambda x: model.stress(u, x),
                               speed)
    return sif_from_integrals(I, tip.material, speed)


class _TipDomain:
    """A tip's J-domain on one state of the model: its square, the points
    and fields' reach (:class:`~.jdomain.DomainPoints`) and the tip's
    material; the integral's geometry for the last speed asked."""

    def __init__(self, model: Model, crack: Crack, own: Crack, which: str, d: float | None,
                 others: Sequence[Crack]):
        if d is None:
            d = default_domain(model, crack, which, others)
        if not (np.isfinite(d) and d > 0):
            raise ValueError(f"domain half side d must be positive, got {d}")
        self.dom = dom = domain_for(crack, which, d)
        where = f"the J-domain of crack {crack.name!r} ({which} tip, d = {d:.4g})"
        why = _room_problem(model, crack, own, which, d, others)
        if why is not None:
            raise ValueError(f"{where} {why}; use a smaller d")
        corners = dom.corners()
        box = np.array([corners[0].min(), corners[1].min(), corners[0].max(),
                        corners[1].max()])
        self.points = pts = DomainPoints(model, box)
        tip_material = model.cell_material[find_cells(model.mesh, dom.tip[:, None])[0]]
        sel = counted_points(dom, pts.x, pts.w)
        if not sel.size:
            raise ValueError(f"{where} holds no integration point: use a larger d (the "
                             f"default is {D_SPACINGS:g} times the nodal spacing at the tip)")
        others_in = np.unique(pts.material[sel])
        if others_in.size > 1:
            raise ValueError(f"{where} spans materials {others_in.tolist()}: the interaction "
                             f"integral needs one material; use a smaller d")
        self.material = model.materials[tip_material]
        self._geometry: tuple[float, IntegralGeometry] | None = None
        self._functional: tuple[float, TipFunctional] | None = None
        self._uses: dict[float, int] = {}
        self.selected = SelectedPoints(pts, sel)

    def geometry(self, speed: float) -> IntegralGeometry:
        """The integral's geometry at ``speed`` (m/s; kept for the last one)."""
        if self._geometry is None or self._geometry[0] != speed:
            self._geometry = (speed, IntegralGeometry(self.dom, self.points.x, self.points.w,
                                                      self.material, speed))
        return self._geometry[1]

    def integrals(self, u: ndarray, vel: ndarray | None, acc: ndarray | None,
                  speed: float) -> ndarray:
        """(I⁽¹⁾, I⁽²⁾) of a state: from the fields at the points the first
        time at a speed (a running tip's domain is used once), through
        :meth:`functional` from the second (a few dot products)."""
        if self._functional is None and self._uses.get(speed, 0) == 0:
            self._uses[speed] = 1
            return self.geometry(speed).integrals(self.selected.samples(u, vel, acc),
                                                  selected=True)
        return self.functional(speed).integrals(u, vel, acc)

    def functional(self, speed: float) -> TipFunctional:
        """The integrals as functionals of u, u̇, ü at ``speed`` (kept for the
        last one)."""
        if self._functional is None or self._functional[0] != speed:
            self._functional = (speed, TipFunctional(self.selected, self.geometry(speed)))
        return self._functional[1]


#: per model: its discontinuities when the tip domains were made, and the
#: tip domains by (crack, tip, d, other cracks); a crack update replaces the
#: model's discontinuities and so empties its entry
_TIP_DOMAINS: WeakKeyDictionary = WeakKeyDictionary()
#: tip domains kept per model (the most recent)
TIP_DOMAINS_KEPT = 16


def check_domain(model: Model, crack: Crack, which: str = "end", d: float | None = None,
                 others: Sequence[Crack] = ()) -> _TipDomain:
    """The J-domain :func:`stress_intensity` integrates over at this tip
    (held while the model's cracks stay); ValueError naming the tip and d
    where it would refuse it (see there)."""
    return _tip_domain(model, crack, model_crack(model, crack), which, d, others)


def _tip_domain(model: Model, crack: Crack, own: Crack, which: str, d: float | None,
                others: Sequence[Crack]) -> _TipDomain:
    """The tip's :class:`_TipDomain`, made again only when the model's
    cracks changed or another tip, d or set of other cracks is asked."""
    disc = getattr(model, "discontinuities", None)
    held = _TIP_DOMAINS.get(model)
    if held is None or held[0] is not disc:
        held = (disc, {})
        _TIP_DOMAINS[model] = held
    key = (crack.name, which, crack.points.tobytes(), crack.points.shape,
           None if d is None else float(d),
           tuple((o.name, o.points.tobytes(), o.points.shape) for o in others))
    tips = held[1]
    if key not in tips:
        if len(tips) >= TIP_DOMAINS_KEPT:
            tips.pop(next(iter(tips)))
        tips[key] = _TipDomain(model, crack, own, which, d, others)
    return tips[key]

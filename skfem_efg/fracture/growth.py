"""Crack growth during an explicit run (seed §3.9, §4.2.5; REFERENCES §6).

:class:`CrackGrowth` is the :class:`~skfem_efg.solvers.protocols.Driver`
of :meth:`Explicit.run` (``driver=growth``; its ``every`` is n_c): every
n_c steps each running tip advances by v·n_cΔt along its segment, the
model's cracks and EFG part and the solver's K and lumped mass are patched
(:meth:`Model.update_cracks` on the solver's matrices, then
``solver.update_matrices``); every L_n steps K_I, K_II
of every active tip come from the dynamic interaction integral (moving-
crack auxiliary fields at the tip's speed) and the maximum hoop-stress
criterion decides: a resting tip with K_eq ≥ K_Ic starts a segment in the
kink direction θ_c; a running tip whose segment has reached the minimum
length (d/2) starts a new segment in the new θ_c, or arrests when
K_eq < K_Ic. Speed: constant, or v = c_R(K_eq/K_Ic − 1) (S3.65) capped
at ``max_speed``; with the stress law segments may be shorter (d/10; S3.9.3).

A tip stops for good, with the reason recorded (``stops``) and a warning,
when its next advance would leave the growth region, the body or the EFG
part, enter a cavity or cross a crack, or when its J-domain no longer fits.
(Interface cells see the cracks too: their EFG functions are cut like the
EFG cells'.) The model holds the cracks (``model.cracks``); a :class:`Tip`
holds only which tip of which crack and how it moves. The crack geometry,
the tip states, K, m and the histories are part of a checkpoint, and the
settings (:meth:`CrackGrowth.settings`) part of its manifest: a resumed run
continues bit-identically, and one with other settings refuses.
"""

from __future__ import annotations

import copy
import time
import warnings
from collections.abc import Sequence
from dataclasses import dataclass, fields
from typing import TYPE_CHECKING

import numpy as np
from numpy import ndarray
from scipy.sparse import csr_matrix

from ..geometry import Crack, segments_cross_many
from ..partition import EFG, find_cells
from .contact import touching_faces
from .criterion import equivalent_k, kink_angle
from .faces import GrowingFaces
from .interaction import SEED_D_SPACINGS, check_domain, spacing_at, stress_intensity
from .release import Release, check_release

if TYPE_CHECKING:
    from ..model import Model
    from ..solvers.explicit import Explicit
    from ..solvers.state import State


@dataclass
class Tip:
    """State of one crack tip: which end of which crack, whether it runs,
    its speed (m/s), the growth direction (rad, global), the length grown on
    its current segment (m), whether the next advance starts a new segment,
    and why it stopped ("" while active)."""

    crack: str
    which: str
    running: bool = False
    speed: float = 0.0
    direction: float = 0.0
    grown: float = 0.0
    new_segment: bool = False
    stopped: str = ""
    length: float = 0.0  # total growth (m)


def _tip_of(crack: Crack, which: str):
    p = crack.points
    if which == "end":
        return p[-1], p[-1] - p[-2]
    return p[0], p[0] - p[1]


class CrackGrowth:
    """Grow the cracks of a :class:`Model` during :meth:`Explicit.run`.

    Parameters
    ----------
    model : the model (with cracks) the solver was built from.
    K_Ic : fracture toughness (Pa√m), > 0.
    speed : crack speed: a number (m/s, constant, 0 < v < c_R) or "stress"
        for v = c_R(K_eq/K_Ic − 1).
    n_c : steps between advances / stiffness updates (seed n_c).
    L_n : steps between criterion checks, a multiple of n_c (seed L_n).
    d : J-domain half side (m); default that of
        :func:`~skfem_efg.fracture.interaction.default_domain` at each
        evaluation (3 nodal spacings at the tip, less where the room is less).
        A d given here must fit at every tip now (ValueError naming the tip
        otherwise); where it stops fitting later, that tip stops.
    region : (xmin, ymin, xmax, ymax) where cracks may grow (seed xcrack);
        default the whole EFG part.
    segment : minimum segment length before a new kink (m); default d/2,
        and d/10 with the stress law, with d the J-domain given or else the
        seed's 1.5 nodal spacings (the seed relaxes d/2 there, S3.9.3;
        not to 0: the J-domain assumes straight faces, and the micrometre
        segments a slow tip makes at each check put kinks deep inside it,
        whose K can turn the path round, as on Kalthoff's 151² nodes).
    tips : [(crack name, "start"|"end"), ...] that may grow; default every tip.
    max_speed : cap of the stress law as a fraction of c_R (default 0.9).
    sif_every : steps between SIF records (multiple of n_c; default L_n).
    release : "gradual" (default: an advance's change of K and m applied
        linearly over the n_c steps that follow, :mod:`.release`; K read
        when the release is complete, before the next advance) or "sudden"
        (the change at once, K read right after the advance, 20–27 % low
        at 1.15 nodal spacings an advance on Freund's plate).
    release_stages : stages S of a gradual release (S divides n_c; the
        driver acts every n_c/S steps); default the largest divisor of n_c
        not above 10.

    Examples
    --------
    An edge crack in a square EFG plate; its end tip may grow:

    >>> import numpy as np, skfem; from skfem_efg import CrackGrowth, Elastic, Model, geometry
    >>> crack = geometry.Crack(np.array([[0.0, 0.5], [0.5, 0.5]]), tips="end", name="c")
    >>> model = Model(skfem.MeshQuad.init_tensor(*2 * [np.linspace(0, 1, 6)]), Elastic(1.0, 0.3),
    ...               efg=(None,) * 4, cracks=[crack])
    >>> [(t.crack, t.which, t.running) for t in CrackGrowth(model, K_Ic=1.0).tips]
    [('c', 'end', False)]
    """

    name = "growth"

    def __init__(self, model: Model, K_Ic: float, speed: float | str = "stress",
                 n_c: int = 300, L_n: int = 1500, d: float | None = None,
                 region: Sequence[float] | None = None, segment: float | None = None,
                 tips: Sequence[tuple[str, str]] | None = None, max_speed: float = 0.9,
                 sif_every: int | None = None, release: str = "gradual",
                 release_stages: int | None = None):
        if model.discontinuities is None or not model.discontinuities.cracks:
            raise ValueError("CrackGrowth needs a model with cracks")
        if not (np.isfinite(K_Ic) and K_Ic > 0):
            raise ValueError(f"K_Ic must be positive, got {K_Ic}")
        for name, val in (("n_c", n_c), ("L_n", L_n)):
            if int(val) != val or val < 1:
                raise ValueError(f"{name} must be a positive integer, got {val}")
        if L_n < n_c or L_n % n_c:
            raise ValueError(f"L_n ({L_n}) must be a multiple of n_c ({n_c}) and not smaller: "
                             f"the criterion is checked at stiffness updates")
        sif_every = L_n if sif_every is None else sif_every
        if int(sif_every) != sif_every or sif_every < n_c or sif_every % n_c:
            raise ValueError(f"sif_every ({sif_every}) must be a multiple of n_c ({n_c})")
        self.model = model
        mats = {id(m): m for m in model.materials}
        self._c_R = min(m.c_R for m in mats.values())
        if isinstance(speed, str):
            if speed != "stress":
                raise ValueError(f"speed must be a number (m/s) or 'stress', got {speed!r}")
        else:
            if not (np.isfinite(speed) and 0 < speed < self._c_R):
                raise ValueError(f"crack speed {speed} m/s must lie in (0, c_R = "
                                 f"{self._c_R:.6g} m/s)")
        if not (0 < max_speed < 1):
            raise ValueError(f"max_speed is a fraction of c_R in (0, 1), got {max_speed}")
        self.K_Ic = float(K_Ic)
        self.speed = speed
        self.max_speed = float(max_speed)
        self.n_c, self.L_n, self.sif_every = int(n_c), int(L_n), int(sif_every)
        self.release, self.release_stages = check_release(release, release_stages, self.n_c)
        self.every = self.n_c // self.release_stages
        self._release: Release | None = None
        self._faces = GrowingFaces(model, self.n_c)  # the solver's contact follows the cracks
        if d is not None and not (np.isfinite(d) and d > 0):
            raise ValueError(f"d must be positive, got {d}")
        self.d = d
        if segment is not None and not (np.isfinite(segment) and segment >= 0):
            raise ValueError(f"segment must be >= 0, got {segment}")
        self.segment = segment
        self.region = self._check_region(region)
        all_tips = [(c.name, w) for c in model.cracks for w in ("start", "end")
                    if c.tips in (w, "both")]
        if tips is None:
            tips = all_tips
        if isinstance(tips, tuple) and len(tips) == 2 and all(isinstance(t, str) for t in tips):
            tips = [tips]  # one (crack name, which) pair
        try:
            tips = [(str(n), str(w)) for n, w in tips]
        except (TypeError, ValueError):
            raise ValueError(f"tips must be (crack name, which) pairs, e.g. [('notch', 'end')], "
                             f"got {tips!r}") from None
        for t in tips:
            if t not in all_tips:
                raise ValueError(f"no crack tip {t}; the model's tips are {all_tips}")
        self.tips = [Tip(n, w) for n, w in tips]
        if d is not None:  # a d that does not fit now would stop the tip at its first K
            byname = {c.name: c for c in model.cracks}
            for t in self.tips:
                check_domain(model, byname[t.crack], t.which, d, model.cracks)
        self.stops: list = []
        self.timing = {"updates": 0.0, "sifs": 0.0}
        self.updates = 0
        self._solver = None
        self._t_last = 0.0
        self._rows: list = []

    # ------------------------------------------------------------------
    def _check_region(self, region):
        mesh = self.model.mesh
        efg_cells = self.model.partition.kind == EFG
        c = mesh.p[:, mesh.t].mean(axis=1)
        if region is None:
            return None
        box = np.asarray(region, dtype=float).ravel()
        if box.shape != (4,) or not np.all(np.isfinite(box)) or not (box[0] < box[2]
                                                                      and box[1] < box[3]):
            raise ValueError(f"region must be (xmin, ymin, xmax, ymax), got {region}")
        inside = (c[0] > box[0]) & (c[0] < box[2]) & (c[1] > box[1]) & (c[1] < box[3])
        if not inside.any():
            raise ValueError(f"growth region {box.tolist()} contains no cells of the body")
        bad = np.nonzero(inside & ~efg_cells)[0]
        if bad.size:
            raise ValueError(f"growth region {box.tolist()} reaches FE or interface cells "
                             f"(e.g. cell {bad[0]} at ({c[0, bad[0]]:.4g}, {c[1, bad[0]]:.4g})): "
                             f"cracks grow in the EFG part only")
        return box

    def _crack(self, name: str) -> Crack:
        for c in self.model.cracks:
            if c.name == name:
                return c
        raise KeyError(name)

    def _d_at(self, tip_xy) -> float:
        """The J-domain half side the criterion uses at a tip (m)."""
        return self.d if self.d is not None else SEED_D_SPACINGS * spacing_at(self.model, tip_xy)

    def _min_segment(self, tip_xy) -> float:
        if self.segment is not None:
            return self.segment
        return (0.1 if self.speed == "stress" else 0.5) * self._d_at(tip_xy)

    # driver protocol -----------------------------------------------------
    def start(self, solver: Explicit) -> None:
        """Begin a run on ``solver``."""
        solver.signature()  # freeze the checkpoint signature before K is patched in place
        self._solver = solver
        self._t_last = 0.0
        self._rows = []

    def after_step(self, solver: Explicit, state: State) -> None:
        """Every n_c steps: advance the running tips, patch the model's
        cracks and the solver's K and m; every L_n (and ``sif_every``)
        steps: K_I, K_II and the criterion. With a gradual release, every
        n_c/S steps: the next stage of the last advance's release; at n_c
        steps the release completes, K is read, then the tips advance."""
        self._solver = solver
        if state.step == 0:
            return
        stage = state.step % self.n_c // self.every
        if self.release == "gradual":
            self._release_stage(solver, stage if stage else self.release_stages, state.u)
        if state.step % self.n_c:
            return
        check = state.step % self.L_n == 0
        evaluate = check or state.step % self.sif_every == 0
        if evaluate and self.release == "gradual":
            self._evaluate(state, check)
        before = [copy.copy(t) for t in self.tips]
        moved = self._advance(state.t - self._t_last)
        self._t_last = state.t
        if moved:
            t0 = time.perf_counter()
            self._update(solver, moved, before, state.u)
            self.timing["updates"] += time.perf_counter() - t0
        if evaluate and self.release == "sudden":
            self._evaluate(state, check)

    def _release_stage(self, solver: Explicit, stage: int, u: ndarray) -> None:
        """Stage ``stage`` of the pending release into the solver's K and m
        (in place) and its contact (settled at ``u``); the release ends at
        its last stage."""
        plan = self._release
        if plan is None:
            return
        t0 = time.perf_counter()
        plan.apply(solver.K, solver.m, stage)
        solver.update_masses(plan.mpos)
        self._faces.stage(solver, stage / plan.stages, stage >= plan.stages, u)
        if stage >= plan.stages:
            self._release = None
        self.timing["updates"] += time.perf_counter() - t0

    def _update(self, solver: Explicit, cracks: list, before: list, u: ndarray) -> None:
        """The one exchange of K and m: the model takes the advanced cracks
        and patches the solver's K and m in place, and the solver takes
        them back. When the model refuses (it is then left as it was), the
        tips that moved go back to ``before`` and stop."""
        gradual = self.release == "gradual"
        before_cracks = {c.name: c for c in self.model.cracks}
        if gradual:
            K0 = solver.K
            old, m_old = (K0.data.copy(), K0.indptr, K0.indices), solver.m.copy()
        try:
            K, m, _ = self.model.update_cracks(cracks, solver.K, solver.m, inplace=True)
        except ValueError as err:
            self._undo_advance(before, err)
        else:
            if gradual:
                K = K.tocsr()
                self._release = Release(old, m_old, K, m, self.release_stages)
                self._release.apply(K, m, 0)
            solver.update_matrices(K, m)
            self._faces.updated(solver, before_cracks, gradual, u)  # the faces follow
            self.updates += 1

    # ------------------------------------------------------------------
    def _advance(self, dt: float):
        """Move running tips by v·dt; the new crack list, or None."""
        cracks = {c.name: c for c in self.model.cracks}
        changed = False
        for tip in self.tips:
            if not tip.running or tip.stopped:
                continue
            c = cracks[tip.crack]
            pts = c.points if tip.which == "end" else c.points[::-1]
            ds = tip.speed * dt
            if ds <= 0:
                continue
            old = pts[-1]
            if tip.new_segment:  # a kink: a new vertex in the growth direction
                e = np.array([np.cos(tip.direction), np.sin(tip.direction)])
            else:  # extend the last segment along itself
                e = (old - pts[-2]) / np.hypot(*(old - pts[-2]))
            new = old + e * ds
            reason = self._blocked(old, new, tip, cracks)
            if reason:
                self._stop(tip, reason, old)
                continue
            if tip.new_segment:
                pts_new = np.vstack([pts, new])
                tip.grown = ds
                tip.new_segment = False
            else:
                pts_new = np.vstack([pts[:-1], new])
                tip.grown += ds
            tip.length += ds
            if tip.which == "start":
                pts_new = pts_new[::-1]
            cracks[tip.crack] = Crack(pts_new, tips=c.tips, name=c.name)
            changed = True
        return list(cracks.values()) if changed else None

    def _undo_advance(self, before: list, err: Exception) -> None:
        """The cracks could not take this advance (the update raised ``err``,
        e.g. a singular moment matrix between a new segment and another
        crack): the tips that moved go back and stop, with the reason."""
        for tip, was in zip(self.tips, before):
            if tip.length != was.length:
                vars(tip).update(vars(was))
                c = self._crack(tip.crack)
                xy = c.points[-1] if tip.which == "end" else c.points[0]
                self._stop(tip, f"the model cannot take its next advance ({err})", xy)

    def _blocked(self, old: ndarray, new: ndarray, tip: Tip, cracks: dict) -> str:
        """Why the tip may not move old → new ("" when it may)."""
        model = self.model
        if self.region is not None:
            b = self.region
            if not (b[0] < new[0] < b[2] and b[1] < new[1] < b[3]):
                return f"it would leave the growth region at ({new[0]:.4g}, {new[1]:.4g})"
        s = np.linspace(0.0, 1.0, 9)[1:]
        pts = old[:, None] + (new - old)[:, None] * s
        cells = find_cells(model.mesh, pts)
        if np.any(cells < 0):
            return f"it reached the boundary near ({new[0]:.4g}, {new[1]:.4g})"
        if np.any(model.partition.kind[cells] != EFG):
            return f"it reached the FE/interface part near ({new[0]:.4g}, {new[1]:.4g})"
        disc = model.discontinuities
        if disc.cavities and disc.inside_cavity(pts).any():
            return f"it reached a cavity near ({new[0]:.4g}, {new[1]:.4g})"
        for name, c in cracks.items():
            segs = c.segments
            if name == tip.crack:  # all but the segment(s) at this tip
                segs = segs[:-2] if tip.which == "end" else segs[2:]
            if len(segs) and segments_cross_many(old, new, segs[:, 0], segs[:, 1]).any():
                return f"it reached crack {name!r} near ({new[0]:.4g}, {new[1]:.4g})"
        return ""

    def _stop(self, tip: Tip, reason: str, where: ndarray) -> None:
        tip.stopped = reason
        tip.running = False
        tip.speed = 0.0
        self.stops.append((tip.crack, tip.which, reason))
        warnings.warn(f"crack {tip.crack!r} ({tip.which} tip) stops at ({where[0]:.4g}, "
                      f"{where[1]:.4g}): {reason}", stacklevel=3)

    def _evaluate(self, state, check: bool) -> None:
        t0 = time.perf_counter()
        cracks = self.model.cracks
        faces = touching_faces(self._solver)
        row = [state.t]
        for tip in self.tips:
            c = self._crack(tip.crack)
            xy, dvec = _tip_of(c, tip.which)
            KI = KII = np.nan
            if not tip.stopped:
                try:
                    KI, KII = stress_intensity(self.model, state.u, c, tip.which,
                                               self.d, others=cracks,
                                               velocity=state.v, acceleration=state.a,
                                               speed=tip.speed if tip.running else 0.0,
                                               faces=faces)
                except ValueError as err:
                    self._stop(tip, f"its J-domain no longer fits ({err})", xy)
            closed = KI < 0 and GrowingFaces.closed_at(faces, xy, np.sqrt(2.0) * self._d_at(xy))
            KI_c = 0.0 if closed else KI  # faces touch inside its J-domain: K_II alone
            Keq = equivalent_k(KI_c, KII) if np.isfinite(KI) else np.nan
            if check and not tip.stopped and np.isfinite(Keq):
                self._criterion(tip, KI_c, KII, Keq, xy, dvec)
            row += [KI, KII, Keq, tip.speed, xy[0], xy[1], float(tip.running)]
        self._rows.append(row)
        self.timing["sifs"] += time.perf_counter() - t0

    def _criterion(self, tip: Tip, KI, KII, Keq, xy, dvec) -> None:
        grows = Keq >= self.K_Ic
        current = float(np.arctan2(dvec[1], dvec[0]))
        if tip.running and tip.grown < self._min_segment(xy):
            if self.speed == "stress":
                tip.speed = self._speed_of(Keq) if grows else tip.speed
            return
        if not grows:
            tip.running = False
            tip.speed = 0.0
            return
        tip.direction = current + float(kink_angle(KI, KII))
        tip.speed = self._speed_of(Keq)
        tip.running = tip.speed > 0
        tip.new_segment = True
        tip.grown = 0.0

    def _speed_of(self, Keq: float) -> float:
        if self.speed != "stress":
            return float(self.speed)
        return float(min(self._c_R * (Keq / self.K_Ic - 1.0), self.max_speed * self._c_R))

    # ------------------------------------------------------------------
    def data(self) -> dict:
        """Histories at SIF records: t (n,), and per tip (n, ntips): KI, KII,
        Keq (Pa√m), speed (m/s), x, y (m), running (0/1)."""
        n = len(self.tips)
        a = np.array(self._rows, dtype=float).reshape(-1, 1 + 7 * n)
        out = {"t": a[:, 0]}
        for k, key in enumerate(("KI", "KII", "Keq", "speed", "x", "y", "running")):
            out[key] = a[:, 1 + k::7]
        return out

    def paths(self) -> dict:
        """Crack name → (k, 2) polyline now."""
        return {c.name: c.points.copy() for c in self.model.cracks}

    def settings(self) -> dict:
        """What a checkpoint compares on resume: the growth settings, the
        tips that may grow, the model's cracks (name, tips) and options."""
        opts = self.model.options
        return {"K_Ic": self.K_Ic, "speed": self.speed, "n_c": self.n_c, "L_n": self.L_n,
                "sif_every": self.sif_every, "d": self.d, "segment": self.segment,
                "max_speed": self.max_speed, "release": self.release,
                "release_stages": self.release_stages,
                "region": None if self.region is None else self.region.tolist(),
                "tips": [[t.crack, t.which] for t in self.tips],
                "cracks": [[c.name, c.tips] for c in self.model.cracks],
                "model options": {g: {f.name: getattr(getattr(opts, g), f.name)
                                      for f in fields(getattr(opts, g)) if f.compare}
                                  for g in ("fe", "efg", "crack")}}

    def get_state(self) -> dict:
        """The cracks, the tips, the histories and the solver's K and m as
        arrays (for a checkpoint)."""
        cracks = self.model.cracks
        solver = self._solver
        out = {"rows": np.array(self._rows, dtype=float).reshape(-1, 1 + 7 * len(self.tips)),
               "t_last": np.array([self._t_last]),
               "crack_points": np.concatenate([c.points for c in cracks]),
               "crack_sizes": np.array([len(c.points) for c in cracks]),
               "tip_values": np.array([[t.running, t.speed, t.direction, t.grown,
                                        t.new_segment, t.length] for t in self.tips],
                                      dtype=float),
               "tip_stopped": np.array([t.stopped for t in self.tips]),
               "updates": np.array([self.updates])}
        if self._release is not None:
            out.update(self._release.get_state())
        out.update(self._faces.get_state(solver))
        if solver is not None:
            out.update(K_data=solver.K.data, K_indices=solver.K.indices,
                       K_indptr=solver.K.indptr, m=solver.m)
        return out

    def set_state(self, state: dict) -> None:
        """Restore the cracks (in the model), the tips, the histories and the
        solver's K and m from :meth:`get_state`'s arrays."""
        sizes = state["crack_sizes"].astype(int)
        pts = np.split(state["crack_points"], np.cumsum(sizes)[:-1])
        cracks = [Crack(p, tips=c.tips, name=c.name) for p, c in zip(pts, self.model.cracks)]
        self.model.update_cracks(cracks)
        for tip, vals, why in zip(self.tips, state["tip_values"], state["tip_stopped"]):
            tip.running, tip.speed, tip.direction, tip.grown = (bool(vals[0]), float(vals[1]),
                                                               float(vals[2]), float(vals[3]))
            tip.new_segment, tip.length = bool(vals[4]), float(vals[5])
            tip.stopped = str(why)
        self._rows = [list(r) for r in state["rows"]]
        self._t_last = float(state["t_last"][0])
        self.updates = int(state["updates"][0])
        self._release = Release.from_state(state)
        self._faces.set_state(state, self._solver)
        if "K_data" in state and self._solver is not None:
            N = self._solver.N
            K = csr_matrix((state["K_data"], state["K_indices"], state["K_indptr"]),
                           shape=(N, N))
            self._solver.update_matrices(K, state["m"])

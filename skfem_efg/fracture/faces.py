"""The contact points of growing cracks: rebuilt at every crack update, and
blended like K and m while an advance is released gradually.

An update changes the shape functions round the old tip, so the gap
operator B of the same faces changes too. A gradual release moves K and m
from the old model to the new one over the next n_c steps
(:mod:`.release`); the faces that existed before the advance keep their
points, and their B moves the same way, B(s) = B_old + s (B_new − B_old),
so the constraint measures the gap of the field the blend integrates
(measured through the new functions alone, a field still bonded ahead of
the old tip reads as open or overlapping faces, and the contact forces
pump energy in). The advance's own faces, still partly bonded, join when
the release completes.

A contact rebuilt on new points (an advance released at once, or the
join where a release completes) is first *settled* on the displacement of
that moment (:func:`settled`): where its faces read as overlapping, by a
field that was bonded there an instant before, the overlap is allowed and
taken away over the n_c steps to the next update (the step kernel lowers
it each step). The blend's stages are not settled: each would measure
again the overlap the last one allowed and keep it for good. Pushed apart at
once, the faces took an impulse of the overlap over Δt, which pumped
energy in: the beam on the linear basis with contact blew up at the first
rebuild whose new points read as overlapping (by 5.6e-9 m², about 2 µm
over a face piece, where the faces before were open by 1e-11).
"""

from __future__ import annotations

from dataclasses import replace
from typing import TYPE_CHECKING

import numpy as np
from scipy.sparse import csr_matrix

from ..geometry import Crack
from .contact import face_contact

if TYPE_CHECKING:
    from ..model import Model
    from ..solvers.contact import Contact
    from ..solvers.explicit import Explicit


def settled(contact: Contact, u: np.ndarray, steps: int) -> Contact:
    """``contact`` allowed the overlap its faces read at ``u`` (N,),
    max(0, −g) a point, taken away linearly over ``steps`` steps, so that
    no face is pushed apart at once."""
    overlap = np.maximum(0.0, -contact.gaps(u))
    if not overlap.any():
        return contact
    settle = contact.settle + overlap
    return replace(contact, settle=settle, settle_drop=settle / max(int(steps), 1))


class GrowingFaces:
    """Keeps a solver's contact on a growing model's cracks."""

    def __init__(self, model: Model, settle_steps: int = 1):
        self.model = model
        self.settle_steps = int(settle_steps)  # over which a measured overlap goes
        self.before: dict | None = None  # the cracks before the advance being released
        self.old: csr_matrix | None = None  # B of those faces in the model before it
        self.new: Contact | None = None  # the same faces in the model after it
        self.s = 0.0  # where the blend is

    def build(self, template: Contact, cracks: dict | None = None) -> Contact:
        """The contact of ``template``'s cracks (all without names), on the
        geometry ``cracks`` (name → Crack; default the model's), with its
        points per spacing and openings."""
        geom = cracks or {c.name: c for c in self.model.cracks}
        names = template.cracks or [c.name for c in self.model.cracks]
        return face_contact(self.model, [geom[n] for n in names],
                            per_spacing=template.per_spacing, openings=template.openings)

    def updated(self, solver: Explicit, before: dict, gradual: bool, u: np.ndarray) -> None:
        """After a crack update: the solver's contact on the grown cracks, or,
        with a gradual release, on the cracks ``before`` it with B at the
        start of its blend; settled at the displacement ``u`` (N,)."""
        if solver.contact is None:
            return
        if not gradual:
            self.before = self.old = self.new = None
            solver.update_contact(self._settled(self.build(solver.contact), u))
            return
        old = solver.contact
        new = self.build(old, before)
        same = old.n == new.n and np.array_equal(old.points, new.points)
        self.before, self.new, self.s = before, new, 0.0
        self.old = old.B if same else new.B  # B_old: the faces as the old model saw them
        solver.update_contact(replace(new, B=self.old))

    def stage(self, solver: Explicit, s: float, last: bool, u: np.ndarray) -> None:
        """Stage s ∈ (0, 1] of the release: B(s); at the last, the grown
        cracks' contact in the new model, settled at ``u`` (N,)."""
        if solver.contact is None or self.before is None:
            return
        if last:
            template = self.new
            self.before = self.old = self.new = None
            solver.update_contact(self._settled(self.build(template), u))
        else:
            self.s = float(s)
            blend = replace(self.new, B=self.old + self.s * (self.new.B - self.old))
            solver.update_contact(blend)

    def _settled(self, contact: Contact, u: np.ndarray) -> Contact:
        return settled(contact, u, self.settle_steps)

    @staticmethod
    def closed_at(faces: tuple | None, xy, radius: float) -> bool:
        """Whether a touching face piece of ``faces`` (ends (k, 2, 2),
        normals) has an end within ``radius`` of the point ``xy``."""
        if faces is None or not len(faces[0]):
            return False
        r = np.hypot(*(faces[0] - np.asarray(xy)).transpose(2, 0, 1))
        return bool(r.min() <= radius)

    # ------------------------------------------------------------------
    def get_state(self, solver: Explicit | None) -> dict:
        """Arrays a checkpoint stores: the overlap the solver's contact still
        allows and its drop a step and, inside a release, the faces before
        it and their B_old."""
        out = {}
        if solver is not None and solver.contact is not None:
            out["contact_settle"] = solver.contact.settle.copy()
            out["contact_drop"] = solver.contact.settle_drop.copy()
        if self.before is None:
            return out
        faces = [self.before[c.name] for c in self.model.cracks]
        B = self.old.tocsr()
        return {**out, "faces_points": np.concatenate([c.points for c in faces]),
                "faces_sizes": np.array([len(c.points) for c in faces]),
                "faces_B_data": B.data, "faces_B_indices": B.indices,
                "faces_B_indptr": B.indptr, "faces_B_shape": np.array(B.shape),
                "faces_s": np.array([self.s])}

    def set_state(self, state: dict, solver: Explicit | None) -> None:
        """Restore :meth:`get_state` (the model already on the restored
        cracks) and the solver's contact where its blend was, with its
        settled gaps at rest."""
        self.before = self.old = self.new = None
        if solver is None or solver.contact is None:
            return
        if "faces_sizes" not in state:
            self._restored(solver, self.build(solver.contact), state)
            return
        pts = np.split(state["faces_points"], np.cumsum(state["faces_sizes"].astype(int))[:-1])
        self.before = {c.name: Crack(p, tips=c.tips, name=c.name)
                       for p, c in zip(pts, self.model.cracks)}
        self.new = self.build(solver.contact, self.before)
        self.old = csr_matrix((state["faces_B_data"], state["faces_B_indices"],
                               state["faces_B_indptr"]),
                              shape=tuple(int(v) for v in state["faces_B_shape"]))
        self.s = float(state["faces_s"][0])
        self._restored(solver, replace(self.new, B=self.old + self.s * (self.new.B - self.old)),
                       state)

    @staticmethod
    def _restored(solver: Explicit, contact: Contact, state: dict) -> None:
        """``contact`` into the solver with the checkpoint's allowed overlap."""
        settle = state.get("contact_settle")
        if settle is not None:
            if settle.shape != (contact.n,):
                raise ValueError(f"checkpoint: {settle.shape[0]} allowed overlaps for "
                                 f"{contact.n} contact points")
            contact = replace(contact, settle=settle, settle_drop=state["contact_drop"])
        solver.update_contact(contact)

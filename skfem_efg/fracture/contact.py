"""Contact points along a model's crack faces: where they sit, their
weights and the gap operator through each side's shape functions.

Each crack segment is cut into equal pieces about one nodal spacing
long (``per_spacing``), a point at each piece's middle. At a point x on
a face with unit normal n (the segment's left),
the gap is g = n · (u(x + εn) − u(x − εn)), ε = 10⁻⁶ × the spacing: u on
either side comes from the functions that side sees (visibility or
diffraction cut them at the crack), so g > 0 is an opening and g < 0 an
overlap. See :mod:`skfem_efg.solvers.contact` for the penalty and its
step bound.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np
from scipy.sparse import diags

from ..geometry import Crack
from ..partition import EFG
from ..solvers.contact import Contact
from .interaction import spacing_at

if TYPE_CHECKING:
    from ..model import Model

#: relative offset of the side points from the face (× nodal spacing)
SIDE_OFFSET = 1e-6


def face_points(model: Model, cracks: Sequence[Crack], per_spacing: float = 1.0) -> tuple:
    """(points (n, 2), unit normals (n, 2), length shares (n,), spacing
    (n,)) of the contact points of ``cracks``: each segment in equal pieces
    no longer than 1/``per_spacing`` nodal spacings, a point at each
    piece's middle."""
    pts, nrm, wts, hs = [], [], [], []
    for c in cracks:
        for a, b in c.segments:
            d = b - a
            length = float(np.hypot(*d))
            h = spacing_at(model, 0.5 * (a + b))
            pieces = max(1, int(np.ceil(length * per_spacing / h)))
            s = (np.arange(pieces) + 0.5) / pieces
            pts.append(a[None] + s[:, None] * d[None])
            nrm.append(np.repeat([[-d[1] / length, d[0] / length]], s.size, axis=0))
            wts.append(np.full(s.size, length / s.size))
            hs.append(np.full(s.size, h))
    if not pts:
        return np.zeros((0, 2)), np.zeros((0, 2)), np.zeros(0), np.zeros(0)
    return np.vstack(pts), np.vstack(nrm), np.concatenate(wts), np.concatenate(hs)


def face_contact(model: Model, cracks: Sequence[Crack] | None = None,
                 per_spacing: float = 1.0) -> Contact:
    """The :class:`Contact` of the faces of ``cracks`` (default: all the
    model's), ``per_spacing`` points per nodal spacing along them. Every
    point must lie in the EFG part (ValueError naming it)."""
    cracks = list(model.cracks if cracks is None else cracks)
    x, n, w, h = face_points(model, cracks, per_spacing)
    if not x.shape[0]:
        raise ValueError("face contact needs cracks")
    sides = []
    for sign in (1.0, -1.0):
        xs = (x + sign * SIDE_OFFSET * h[:, None] * n).T
        cells = model.find_cells(xs)
        bad = np.nonzero((cells < 0) | (model.partition.kind[np.maximum(cells, 0)] != EFG))[0]
        if bad.size:
            k = bad[0]
            raise ValueError(f"crack face point ({x[k, 0]:.6g}, {x[k, 1]:.6g}) lies outside "
                             f"the EFG part: crack-face contact needs cracks in EFG cells")
        sides.append(model.probes_at(xs, cells))
    P = sides[0] - sides[1]
    m = x.shape[0]
    B = diags(n[:, 0]) @ P[:m] + diags(n[:, 1]) @ P[m:]
    B = B.tocsr()
    B.eliminate_zeros()
    return Contact(B, points=x, normals=n, lengths=w, per_spacing=per_spacing)

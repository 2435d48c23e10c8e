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
from scipy.sparse import csr_matrix, diags

from ..geometry import Crack
from ..partition import EFG
from ..solvers.contact import Contact
from .interaction import spacing_at

if TYPE_CHECKING:
    from ..model import Model
    from ..solvers.explicit import Explicit

#: relative offset of the side points from the face (× nodal spacing)
SIDE_OFFSET = 1e-6


#: Gauss points per face element of the weighted gaps
FACE_GAUSS = 4


def face_elements(model: Model, cracks: Sequence[Crack], per_spacing: float = 1.0) -> tuple:
    """The faces of ``cracks`` as 1D linear elements about 1/``per_spacing``
    nodal spacings long: their Gauss points (q, 2), unit normals (q, 2),
    weights (q,) and nodal spacing (q,), and the weighting W (face nodes,
    q) with W[I, g] = w_g N_I(x_g) (hat functions N_I on each crack's
    polyline), the face nodes (n, 2) and the elements' node pairs (m, 2)."""
    xg, ng, wg, hg, rows, cols, vals, nodes, elements = [], [], [], [], [], [], [], [], []
    gp, gw = np.polynomial.legendre.leggauss(FACE_GAUSS)
    gp, gw = 0.5 * (gp + 1.0), 0.5 * gw
    q0 = 0
    for c in cracks:
        nodes.append(c.points[0])
        for a, b in c.segments:
            d = b - a
            length = float(np.hypot(*d))
            h = spacing_at(model, 0.5 * (a + b))
            pieces = max(1, int(np.ceil(length * per_spacing / h)))
            for e in range(pieces):
                left = len(nodes) - 1
                nodes.append(a + (e + 1) / pieces * d)
                s = (e + gp) / pieces
                xg.append(a[None] + s[:, None] * d[None])
                ng.append(np.repeat([[-d[1] / length, d[0] / length]], gp.size, axis=0))
                w = gw * length / pieces
                wg.append(w)
                hg.append(np.full(gp.size, h))
                q = q0 + np.arange(gp.size)
                elements.append((left, left + 1))
                rows += [np.full(gp.size, left), np.full(gp.size, left + 1)]
                cols += [q, q]
                vals += [w * (1 - gp), w * gp]
                q0 += gp.size
    if not xg:
        z = np.zeros((0, 2))
        return z, z, np.zeros(0), np.zeros(0), csr_matrix((0, 0)), z, np.zeros((0, 2), int)
    W = csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                   shape=(len(nodes), q0))
    return (np.vstack(xg), np.vstack(ng), np.concatenate(wg), np.concatenate(hg), W,
            np.array(nodes), np.array(elements, dtype=np.int64))


def face_contact(model: Model, cracks: Sequence[Crack] | None = None,
                 per_spacing: float = 1.0) -> Contact:
    """The :class:`Contact` of the faces of ``cracks`` (default: all the
    model's): one weighted gap g_I = ∫ N_I g ds per face node, face nodes
    about 1/``per_spacing`` nodal spacings apart. Every Gauss point must lie
    in the EFG part (ValueError naming it)."""
    cracks = list(model.cracks if cracks is None else cracks)
    x, n, w, h, W, nodes, elements = face_elements(model, cracks, per_spacing)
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
    B = (W @ (diags(n[:, 0]) @ P[:m] + diags(n[:, 1]) @ P[m:])).tocsr()
    B.eliminate_zeros()
    normals = W @ n
    normals /= np.hypot(normals[:, 0], normals[:, 1])[:, None]
    return Contact(B, points=nodes, normals=normals, per_spacing=per_spacing,
                   elements=elements)


def touching_faces(solver: Explicit | None) -> tuple | None:
    """The face pieces that touch at the solver's last step (for the
    J-integral's faces' term), or None without contact."""
    if solver is None or getattr(solver, "contact", None) is None:
        return None
    return solver.contact.closed_pieces(solver.contact_forces())

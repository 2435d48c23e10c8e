"""A circular hole in a plate under uniform tension: σ_xx by the hole
against Kirsch's σ_xx = σ(1 + ½(a/r)² + 3/2(a/r)⁴) on the y-axis.

The square plate [−W, W]² carries σ_xx = 1 on x = ±W (plane stress, E = 1,
ν = 0.3); nodes at spacing h within ``fine`` of the centre, the spacing
growing by ``growth`` a cell beyond; EFG inside a box, FE outside.
"""

from __future__ import annotations

import numpy as np
from numpy import ndarray

from .grids import graded_axis


def kirsch(r: ndarray, a: float) -> ndarray:
    """Kirsch's σ_xx/σ on the y-axis at distance r from the hole's centre."""
    return 1 + 0.5 * (a / r) ** 2 + 1.5 * (a / r) ** 4


def hole_stress(r, a: float, h: float, fine: float, width: float, growth: float,
                efg: float, **options) -> ndarray:
    """σ_xx at (0, r) by a hole of radius a in the plate of half side
    ``width``, EFG for |x|, |y| < ``efg``; ``options`` go to
    :class:`~skfem_efg.Model` (dmax, cavity_criterion, efg_gauss, …)."""
    import skfem

    from ..geometry import Circle
    from ..materials import Elastic
    from ..model import Model

    c = graded_axis(h, fine, width, growth)
    m = skfem.MeshQuad.init_tensor(c, c)
    model = Model(m, Elastic(1.0, 0.3, plane="stress"), efg=(-efg, efg, -efg, efg),
                  cavities=[Circle(0.0, 0.0, a)], **options)
    f = (model.traction(lambda x: np.isclose(x[0], width), (1.0, 0.0))
         + model.traction(lambda x: np.isclose(x[0], -width), (-1.0, 0.0)))
    bl = int(np.argmin(np.hypot(m.p[0] + width, m.p[1] + width)))
    br = int(np.argmin(np.hypot(m.p[0] - width, m.p[1] + width)))
    D = np.concatenate([model.dofs(nodes=[bl]), model.dofs(nodes=[br], components="y")])
    u = model.solve(model.stiffness(), f, D=D)
    r = np.asarray(r, dtype=float)
    return model.stress(u, np.array([0 * r, r]))[0]

"""Williams' near-tip field on a square patch: K known exactly for any tip
position, crack angle, node perturbation and Poisson ratio.

The square [−1, 1]² (n × n cells of size h = 2/n, shifted so that the tip
at the origin sits at ``tip`` = (f₁, f₂) of its cell) holds a straight
crack from the boundary to the tip at ``angle``. The leading Williams
displacement (K_I, K_II; plane strain) is imposed on the whole boundary,
so the exact solution is that field and the exact K are K_I, K_II: the
K error measures the discretisation (basis, quadrature, J-domain) alone,
with no reference solution to converge.
"""

from __future__ import annotations

import numpy as np

#: the patch's imposed K (K_II ≠ 0 checks the mixed-mode split)
K_EXACT = (1.0, 0.5)


def patch_mesh(n: int, tip=(0.5, 0.5), perturb: float = 0.0, seed: int = 0):
    """The patch's quad mesh: (n+1)² nodes, the origin at fraction ``tip``
    of its cell; interior nodes moved by up to ``perturb`` × h in each
    direction, boundary nodes along their side (seeded)."""
    import skfem

    n = int(n)
    if n < 4 or n % 2:
        raise ValueError(f"the patch needs an even n >= 4 cells per side, got {n}")
    if not all(0.0 <= f < 1.0 for f in tip):
        raise ValueError(f"tip fractions must lie in [0, 1), got {tip}")
    if not 0.0 <= perturb < 0.5:
        raise ValueError(f"perturb must lie in [0, 0.5) of the spacing, got {perturb}")
    h = 2.0 / n
    x = np.linspace(-1, 1, n + 1) - tip[0] * h
    y = np.linspace(-1, 1, n + 1) - tip[1] * h
    m = skfem.MeshQuad.init_tensor(x, y)
    if perturb:
        p = m.p.copy()
        rng = np.random.default_rng(seed)
        move = rng.uniform(-perturb * h, perturb * h, p.shape)
        on_x = np.isclose(p[0], x[0]) | np.isclose(p[0], x[-1])  # on a vertical side
        on_y = np.isclose(p[1], y[0]) | np.isclose(p[1], y[-1])
        move[0, on_x] = 0.0
        move[1, on_y] = 0.0
        m = skfem.MeshQuad(p + move, m.t)
    return m


def williams_patch(n: int = 20, tip=(0.5, 0.5), angle: float = 0.0, enrich: str | None = None,
                   perturb: float = 0.0, seed: int = 0, nu: float = 0.3, d: float | None = None,
                   solution: bool = False, **options) -> tuple:
    """Relative errors (K_I, K_II) of :func:`~skfem_efg.fracture.stress_intensity`
    (its default J-domain unless ``d`` [m]) on the patch; ``options`` go to
    :class:`~skfem_efg.Model` (dmax, efg_gauss, criterion, …). With
    ``solution=True``: (model, u, crack) instead."""
    from ..boundary import Dirichlet
    from ..fracture import stress_intensity
    from ..fracture.fields import williams_displacement
    from ..geometry import Crack
    from ..materials import Elastic
    from ..model import Model

    mat = Elastic(1.0, nu, plane="strain")
    m = patch_mesh(n, tip, perturb, seed)
    c, s = np.cos(angle), np.sin(angle)
    lo, hi = m.p.min(axis=1), m.p.max(axis=1)
    # the crack runs from the tip at the origin backwards to the boundary
    back = [(lo[0] / -c) if c > 0 else (hi[0] / -c) if c < 0 else np.inf,
            (lo[1] / -s) if s > 0 else (hi[1] / -s) if s < 0 else np.inf]
    t = min(back)
    crack = Crack(np.array([[-c * t, -s * t], [0.0, 0.0]]), tips="end")
    KI, KII = K_EXACT

    def exact(p):
        X, Y = c * p[0] + s * p[1], -s * p[0] + c * p[1]
        ul = williams_displacement(np.hypot(X, Y), np.arctan2(Y, X), KI, KII, mat.mu, mat.kappa)
        return np.array([c * ul[0] - s * ul[1], s * ul[0] + c * ul[1]])

    model = Model(m, mat, efg=(None, None, None, None), cracks=[crack], enrich=enrich, **options)
    u = model.solve(model.stiffness(), np.zeros(model.N),
                    bcs=[Dirichlet(model.efg_boundary(m.boundary_facets()), exact)])
    if solution:
        return model, u, crack
    k1, k2 = stress_intensity(model, u, crack, d=d)
    return float(k1 / KI - 1), float(k2 / KII - 1)

"""Fleming's enrichment at a kinked crack: θ follows the crack's path, so
the branch cut of the √r terms is the crack itself, not the line behind
its last segment (mls/polynomials.py, Discontinuities.tip_table)."""

import numpy as np
import skfem

from skfem_efg import Elastic, Model
from skfem_efg.bases.discontinuity import Discontinuities
from skfem_efg.geometry import Crack
from skfem_efg.solvers.stepsize import estimate_omega_max

MAT = Elastic(1.0, 0.3, 1.0, plane="strain")
KINKED = np.array([[0.0, 0.0], [0.5, 0.0], [0.55, 0.03]])  # 31° kink, 0.058 behind the tip


def _model(points, n=10):
    """SENT-like plate [0, 1] × [-1, 1], n × 2n cells, all EFG, Fleming."""
    mesh = skfem.MeshQuad.init_tensor(np.linspace(0, 1, n + 1), np.linspace(-1, 1, 2 * n + 1))
    crack = Crack(np.asarray(points, dtype=float), tips="end", name="c")
    return Model(mesh, MAT, efg=(None, None, None, None), cracks=[crack], enrich="fleming",
                 dmax=3.0)


def test_a_straight_crack_keeps_the_plain_tip_data():
    """Straight cracks (and kinks beyond the reach) give the kernels the
    3-column tip rows (x_t, y_t, α) of the unmodified Fleming basis."""
    straight = Discontinuities([Crack(np.array([[0.0, 0.0], [0.5, 0.0]]), tips="end")],
                               enrich="fleming")
    assert straight.tip_table(0.3).shape == (1, 3)
    far = Discontinuities([Crack(np.array([[0.0, 0.2], [0.2, 0.0], [0.9, 0.0]]),
                                 tips="end")], enrich="fleming")
    assert far.tip_table(0.3).shape == (1, 3)  # the kink is 0.7 behind the tip
    near = Discontinuities([Crack(KINKED, tips="end")], enrich="fleming")
    assert near.tip_table(0.3).shape[1] > 3


def test_the_stable_step_of_a_kinked_crack_is_that_of_a_straight_one():
    """A kink within the enrichment radius keeps ω_max near the straight
    crack's: ω_kinked / ω_straight = 0.70 (31° kink) and 0.80 (1.5°) at
    10 × 20 cells; with θ = atan2 (branch cut on the line of the last
    segment) they were 0.044 and 6.0, and a growth run blew up at the
    first kink."""
    def omega(points):
        model = _model(points)
        return estimate_omega_max(model.stiffness(), model.mass())

    straight = omega([[0.0, 0.0], [0.5, 0.0]])
    for kinked in (KINKED, [[0.0, 0.0], [0.5, 0.0], [0.5378, 0.001]]):
        ratio = omega(kinked) / straight
        assert 0.5 < ratio < 1.1, ratio

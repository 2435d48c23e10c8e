"""Timoshenko cantilever (REFERENCES §7, §8): FE and EFG on the same nodes."""

import numpy as np
import pytest

from skfem_efg.problems.timoshenko import Cantilever, solve_efg, solve_fe

GRIDS = [(12, 3), (24, 6), (48, 12), (96, 24)]
# REFERENCES §8 anchors (computed with an independent script): relative
# energy errors on these grids
EFG_ANCHOR = [1.16e-2, 6.05e-3, 3.20e-3, 1.65e-3]
Q4_ANCHOR = [0.231, 0.118, 0.059, 0.0297]
# measured 2026-12-17 (README table timoshenko-error-vs-time)
Q4_MEASURED = [0.23113, 0.11793, 0.059275, 0.029676]
EFG_MEASURED = [1.1587e-2, 6.0464e-3, 3.1951e-3, 1.6546e-3]
HYBRID_MEASURED = [0.18253, 0.097147, 0.049836, 0.025199]


def _held(measured, anchors):
    """Relative tolerance per grid: 1.5× the measured distance from the
    anchor (at least 2e-4, so a last-bit change cannot flip it)."""
    return [max(1.5 * abs(m / a - 1), 2e-4) for m, a in zip(measured, anchors)]


def rate(errors):
    return np.log(errors[0] / errors[-1]) / np.log(2 ** (len(errors) - 1))


def test_exact_solution_is_consistent():
    c = Cantilever()
    assert c.tip_deflection == pytest.approx(8.9e-3, rel=1e-12)
    # equilibrium and traction-free top/bottom by finite differences
    x = np.array([[10.0, 30.0], [2.0, -3.0]])
    h = 1e-4
    s = c.stress
    dsx = (s(x + [[h], [0]]) - s(x - [[h], [0]])) / (2 * h)
    dsy = (s(x + [[0], [h]]) - s(x - [[0], [h]])) / (2 * h)
    assert abs(dsx[0] + dsy[2]).max() < 1e-6 * abs(s(x)).max()
    assert abs(dsx[2] + dsy[1]).max() < 1e-6 * abs(s(x)).max()
    assert abs(s(np.array([[5.0], [6.0]]))[2]).max() < 1e-12
    # strain from the displacement equals D^-1 sigma
    u = c.displacement
    exx = (u(x + [[h], [0]]) - u(x - [[h], [0]]))[0] / (2 * h)
    np.testing.assert_allclose(exx, c.strain(x)[0], rtol=1e-6)


def test_fe_q4_matches_anchors():
    """README: "Q4 ... match[es] the REFERENCES anchors (Q4 23.1 % … 2.97 %)".
    Measured 2026-12-17: 0.23113, 0.11793, 0.059275, 0.029676 against
    REFERENCES §8's 23.1 %, 11.8 %, 5.9 %, 2.97 % (0.06, 0.06, 0.47, 0.08 %
    apart); each held at 1.5× its distance from the anchor; rate ≈ 1."""
    errors = [solve_fe(nx, ny).energy_error for nx, ny in GRIDS]
    for e, a, tol in zip(errors, Q4_ANCHOR, _held(Q4_MEASURED, Q4_ANCHOR)):
        assert e == pytest.approx(a, rel=tol), (e, a)
    assert rate(errors) > 0.98


def test_efg_lagrange_matches_anchors():
    """README: "EFG match[es] the REFERENCES anchors (EFG 1.16e-2 … 1.65e-3)".
    Measured 2026-12-17: 1.1587e-2, 6.0464e-3, 3.1951e-3, 1.6546e-3 against
    REFERENCES §8's 1.16e-2, 6.05e-3, 3.20e-3, 1.65e-3 (0.11, 0.06, 0.15,
    0.28 % apart); each held at 1.5× its distance from the anchor."""
    errors = [solve_efg(nx, ny, bc="lagrange").energy_error for nx, ny in GRIDS]
    for e, a, tol in zip(errors, EFG_ANCHOR, _held(EFG_MEASURED, EFG_ANCHOR)):
        assert e == pytest.approx(a, rel=tol), (e, a)
    assert rate(errors) >= 0.9


def test_readme_states_the_anchors():
    """The README's prose under its table quotes REFERENCES §8 as these tests
    hold it (first and last grid of each method)."""
    import re
    from pathlib import Path

    text = " ".join((Path(__file__).resolve().parents[1] / "README.md").read_text().split())
    m = re.search(r"anchors \(Q4 ([\d.]+) % … ([\d.]+) %, EFG ([\d.e-]+) … ([\d.e-]+)\)", text)
    assert m, "README: the anchor sentence under the Timoshenko table moved"
    q0, q1, e0, e1 = (float(v) for v in m.groups())
    assert (q0 / 100, q1 / 100, e0, e1) == (Q4_ANCHOR[0], Q4_ANCHOR[-1],
                                            EFG_ANCHOR[0], EFG_ANCHOR[-1])


@pytest.mark.parametrize("bc", ["nitsche", "penalty"])
def test_efg_other_bcs_converge(bc):
    errors = [solve_efg(nx, ny, bc=bc).energy_error for nx, ny in GRIDS[:3]]
    assert rate(errors) >= 0.9
    lagrange = solve_efg(*GRIDS[2], bc="lagrange").energy_error
    assert errors[-1] < 1.05 * lagrange


def test_fe_and_efg_agree_on_tip_deflection():
    """Richardson estimates of each method's error, without the exact
    answer: the two tip deflections differ by no more than the sum of the
    estimates, and the extrapolated values agree far more closely."""
    tips = {}
    for kind, run in (("FE", solve_fe), ("EFG", solve_efg)):
        coarse, fine = run(24, 6), run(48, 12)
        tips[kind] = [float((r.basis.probes(np.array([[48.0 - 1e-9], [0.0]])) @ r.u)[1])
                      for r in (coarse, fine)]
    est, extrap = {}, {}
    for kind, (c, f) in tips.items():
        est[kind] = abs(f - c) / 3.0  # both converge at O(h²) in the tip deflection
        extrap[kind] = f + (f - c) / 3.0
    fe, efg = tips["FE"][1], tips["EFG"][1]
    assert abs(fe - efg) <= 1.5 * (est["FE"] + est["EFG"])
    assert abs(extrap["FE"] - extrap["EFG"]) <= 0.05 * abs(fe - efg)
    assert extrap["EFG"] == pytest.approx(Cantilever().tip_deflection, rel=2e-5)


def test_efg_on_perturbed_nodes_needs_finer_quadrature():
    """docs/index.md: on 30 %-perturbed nodes the support edges cut the
    background cells anywhere, and 4×4 Gauss points stall the error near
    1e-2 (measured 2026-12-17: 2.2e-2, 1.10e-2, 1.02e-2, 1.03e-2 on 12×3 …
    96×24); 11×11 points restore first-order convergence (2.178e-2,
    9.42e-3, 5.39e-3 on 12×3 … 48×12, rate 1.01). Held at 1.5×: the
    stalled errors both ways, the 11×11 errors from above, the rate ≥ 0.85."""
    c = Cantilever()
    stalled = [solve_efg(nx, ny, mesh=c.mesh(nx, ny, perturb=0.3, seed=1)).energy_error
               for nx, ny in GRIDS[1:3]]
    for e, m in zip(stalled, (1.10e-2, 1.02e-2)):
        assert m / 1.5 <= e <= 1.5 * m, stalled
    fine_q = [solve_efg(nx, ny, intorder=21,
                        mesh=c.mesh(nx, ny, perturb=0.3, seed=1)).energy_error
              for nx, ny in GRIDS[:3]]
    for e, m in zip(fine_q, (2.178e-2, 9.42e-3, 5.39e-3)):
        assert e <= 1.5 * m, fine_q
    assert rate(fine_q) >= 0.85


def test_penalty_factor_trade_off():
    """docs/index.md: penalty on the clamped edge of the 48×12 cantilever,
    energy error 3.2e-3 at factor 1e3 (the default), 2.3e-2 at 1e6 (the
    trial space locks on the edge); measured 2026-12-17 3.22e-3 and
    2.26e-2, held at 1.5× (the 1e6 value both ways: the claim is that it
    is worse)."""
    e3 = solve_efg(48, 12, bc="penalty", factor=1e3).energy_error
    e6 = solve_efg(48, 12, bc="penalty", factor=1e6).energy_error
    assert e3 <= 1.5 * 3.22e-3
    assert 2.26e-2 / 1.5 <= e6 <= 1.5 * 2.26e-2


def test_fe_hybrid_efg_on_the_same_nodes():
    """FE, FE|EFG|FE (EFG in the middle third, interface cells between) and
    pure EFG through the same Model: the hybrid's error lies between, and is
    at most 1.5× the README table's (measured 2026-12-17: 1.83e-1, 9.71e-2,
    4.98e-2, 2.52e-2 on 12×3 … 96×24)."""
    from skfem_efg.problems.timoshenko import solve_model

    rows = []
    for (nx, ny), hy_measured in zip(GRIDS, HYBRID_MEASURED):
        fe = solve_model(nx, ny, None)
        hy = solve_model(nx, ny, (16.0, 32.0, None, None))
        efg = solve_model(nx, ny, (None, None, None, None))
        assert efg.energy_error < hy.energy_error < fe.energy_error
        # the README table's hybrid column, at 1.5× what it measures
        assert hy.energy_error <= 1.5 * hy_measured
        assert hy.basis.partition.summary().count("interface") == 1
        rows.append((fe.energy_error, hy.energy_error, efg.energy_error))
    errors = np.array(rows)
    assert all(rate(errors[:, k]) > 0.85 for k in range(3))
    # the pure-EFG Model is the pure-EFG basis run
    # (to the round-off of two solves of an ill-conditioned system)
    assert rows[-1][2] == pytest.approx(solve_efg(*GRIDS[-1]).energy_error, rel=1e-5)

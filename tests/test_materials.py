import numpy as np
import pytest

from skfem_efg import Elastic


def rayleigh_residual(m):
    x = m.c_R**2
    return (2 - x / m.c_s**2) ** 2 - 4 * np.sqrt(1 - x / m.c_d**2) * np.sqrt(1 - x / m.c_s**2)


@pytest.mark.parametrize("plane", ["stress", "strain"])
@pytest.mark.parametrize("nu", [-0.5, 0.0, 0.2, 0.3, 0.45, 0.499])
def test_lame_D_and_waves(plane, nu):
    m = Elastic(31.37e9, nu, 2400.0, plane=plane)
    E = m.E
    assert m.mu == pytest.approx(E / (2 * (1 + nu)), rel=1e-15)
    if plane == "stress":
        D = E / (1 - nu**2) * np.array([[1, nu, 0], [nu, 1, 0], [0, 0, (1 - nu) / 2]])
        assert m.c_d == pytest.approx(np.sqrt(E / (2400 * (1 - nu**2))), rel=1e-14)
    else:
        D = E / ((1 + nu) * (1 - 2 * nu)) * np.array(
            [[1 - nu, nu, 0], [nu, 1 - nu, 0], [0, 0, (1 - 2 * nu) / 2]])
    np.testing.assert_allclose(m.D, D, rtol=1e-13, atol=1e-13 * abs(D).max())
    assert m.c_s == pytest.approx(np.sqrt(m.mu / 2400), rel=1e-15)
    assert 0 < m.c_R < m.c_s < m.c_d
    assert abs(rayleigh_residual(m)) < 1e-12


def test_rayleigh_known_value():
    # plane strain, nu = 0.25 (Poisson solid): c_R / c_s = sqrt(2 - 2/sqrt(3))
    m = Elastic(1.0, 0.25, 1.0, plane="strain")
    assert m.c_R / m.c_s == pytest.approx(np.sqrt(2 - 2 / np.sqrt(3)), rel=1e-12)


def test_seed_beam_concrete():
    m = Elastic(31.37e9, 0.2, 2400.0, plane="stress")
    assert m.c_d == pytest.approx(3689.9, rel=1e-4)
    assert m.kappa == pytest.approx((3 - 0.2) / 1.2)
    assert m.E_prime == m.E


@pytest.mark.parametrize("kwargs, word", [
    (dict(E=0.0, nu=0.3, rho=1.0), "E"),
    (dict(E=-1.0, nu=0.3, rho=1.0), "E"),
    (dict(E=1.0, nu=0.5, rho=1.0), "nu"),
    (dict(E=1.0, nu=-1.0, rho=1.0), "nu"),
    (dict(E=1.0, nu=0.3, rho=0.0), "rho"),
    (dict(E=1.0, nu=0.3, rho=1.0, plane="axisymmetric"), "plane"),
    (dict(E=float("nan"), nu=0.3, rho=1.0), "E"),
    (dict(E=1.0, nu=0.3, rho=1.0, thickness=0.0), "thickness"),
])
def test_invalid(kwargs, word):
    with pytest.raises(ValueError, match=word):
        Elastic(**kwargs)

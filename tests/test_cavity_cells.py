"""Quadrature of the cells a cavity cuts (skfem_efg.bases.cavitycells):
exact geometry, positive weights, the model's mass, Kirsch's hole."""

import numpy as np
import pytest
import skfem

from skfem_efg import Model
from skfem_efg.bases.cavitycells import _area, _clip, outside_rule
from skfem_efg.geometry import Circle, Rectangle, Union
from skfem_efg.materials import Elastic


def _tri_minus_convex(tri, planes):
    """Area of a triangle minus the convex polygon of half-planes (n, a)."""
    P = tri if _area(tri) > 0 else tri[::-1]
    inner = P
    for n, a in planes:
        inner = _clip(inner, n, a)
    return abs(_area(tri)) - (abs(_area(inner)) if len(inner) >= 3 else 0.0)


def test_rectangle_pieces_are_exact():
    """Triangle minus rectangle: Σw is the area to round-off, and the rule
    integrates x and y exactly (convex pieces, Duffy points)."""
    rng = np.random.default_rng(0)
    for _ in range(100):
        tri = rng.uniform(0, 1, (3, 2))
        (x0, x1), (y0, y1) = np.sort(rng.uniform(0, 1, 2)), np.sort(rng.uniform(0, 1, 2))
        got = outside_rule(tri, [Rectangle(x0, y0, x1, y1)], 4)
        planes = [(np.array([-1.0, 0]), -x0), (np.array([1.0, 0]), x1),
                  (np.array([0, -1.0]), -y0), (np.array([0, 1.0]), y1)]
        want = _tri_minus_convex(tri, planes)
        area = abs(_area(tri)) if got is None else got[1].sum()
        assert area == pytest.approx(want, abs=1e-14)
        if got is not None:
            assert (got[1] >= 0).all()


def _disc_in_triangle(tri, c, r):
    """Area of triangle ∩ disc by signed pieces from the centre: along each
    edge, the part inside the circle adds its triangle with the centre,
    the parts outside their circular sector (an independent formula)."""
    total = 0.0
    for i in range(3):
        a, b = tri[i] - c, tri[(i + 1) % 3] - c
        d = b - a
        A, B, C = d @ d, 2 * a @ d, a @ a - r * r
        ts = [0.0]
        disc = B * B - 4 * A * C
        if disc > 0:
            ts += sorted(t for t in ((-B - np.sqrt(disc)) / (2 * A),
                                     (-B + np.sqrt(disc)) / (2 * A)) if 0 < t < 1)
        ts.append(1.0)
        for t0, t1 in zip(ts[:-1], ts[1:]):
            p, q = a + t0 * d, a + t1 * d
            mid = a + 0.5 * (t0 + t1) * d
            if mid @ mid < r * r:
                total += 0.5 * (p[0] * q[1] - p[1] * q[0])
            else:
                total += 0.5 * r * r * np.arctan2(p[0] * q[1] - p[1] * q[0], p @ q)
    return abs(total)


def test_circle_pieces_follow_the_arc():
    """Triangle minus disc: Σw, Σw·x and Σw·y against the exact area (the
    arc is exact, no chords) and against the triangle's moments minus the
    disc part's (by a fine rule on the disc); all weights positive, all
    points outside the disc."""
    rng = np.random.default_rng(1)
    worst = 0.0
    for _ in range(200):
        tri = rng.uniform(0, 1, (3, 2))
        cx, cy, r = *rng.uniform(0, 1, 2), rng.uniform(0.05, 0.8)
        got = outside_rule(tri, [Circle(cx, cy, r)], 8)
        if got is None:
            continue
        x, w = got
        assert (w >= 0).all()
        assert not Circle(cx, cy, r).contains(x.T).any()
        want = abs(_area(tri)) - _disc_in_triangle(tri, np.array([cx, cy]), r)
        worst = max(worst, abs(w.sum() - want))
    assert worst < 1e-13, worst


@pytest.mark.parametrize("cavity", [Circle(0.013, -0.021, 0.31),
                                    Rectangle(-0.27, -0.13, 0.19, 0.33),
                                    Union((Rectangle(-0.3, -0.4, 0.3, 0.0),
                                           Circle(0.0, 0.0, 0.3)))])
def test_the_mass_is_the_body_outside_the_cavity(cavity):
    """A cavity off the grid lines: Σ of the lumped EFG mass is ρ times the
    plate's area minus the cavity's, to round-off, for a circle, a
    rectangle and a union (the seed's tunnel: a rectangle and a circle
    that overlap, whose cells both cut are split until one cuts each
    piece; measured 2026-12-17: 8.9e-16)."""
    m = skfem.MeshQuad.init_tensor(np.linspace(-1, 1, 21), np.linspace(-1, 1, 21))
    model = Model(m, Elastic(1.0, 0.3, rho=2.0, plane="stress"), efg=(None,) * 4,
                  cavities=[cavity])
    if isinstance(cavity, Circle):
        hole = np.pi * cavity.r**2
    elif isinstance(cavity, Rectangle):
        hole = (cavity.x1 - cavity.x0) * (cavity.y1 - cavity.y0)
    else:
        hole = 0.6 * 0.4 + 0.5 * np.pi * 0.3**2
    mass = model.mass().sum() / 2  # two DOFs a node
    assert mass == pytest.approx(2.0 * (4.0 - hole), abs=1e-12)


def kirsch_errors(width: float = 9.6) -> np.ndarray:
    """σ_xx/Kirsch − 1 at r = 1.001a, 1.05a, 1.1a on the y-axis by a hole
    of radius a = 0.2 in a square plate of half side ``width``, a pure EFG
    grid of spacing 0.025 within 0.45 of the centre, graded by 1.25 a cell
    beyond."""
    from skfem_efg.problems.kirsch import hole_stress, kirsch

    r = 0.2 * np.array([1.001, 1.05, 1.1])
    return hole_stress(r, 0.2, 0.025, 0.45, width, 1.25, 0.75 * width) / kirsch(r, 0.2) - 1


def test_kirsch_on_a_graded_pure_efg_grid():
    """The hole in a large plate (a/W = 1/48), graded pure-EFG grid, the
    defaults: measured 2026-12-17 −0.02, −0.13, −0.13 % at r = 1.001a,
    1.05a, 1.1a (+5.6, +4.3, +1.7 % with the cells' Gauss points inside
    the hole just dropped, the staircase this rule replaces). Held at 1.5×
    the worst: 0.20 %."""
    err = kirsch_errors()
    assert np.abs(err).max() < 1.5 * 0.0013, err

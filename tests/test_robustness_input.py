"""Robustness, bad input: each malformed API call gives a ValueError whose
message names the offending argument (docs/robustness.md lists them), and
nothing returns NaN."""

import warnings

import numpy as np
import pytest
import skfem
from conftest import grid

from skfem_efg import (
    CrackGrowth,
    Dirichlet,
    EFGBasis,
    Elastic,
    EnergyHistory,
    Explicit,
    Load,
    Model,
    PointHistory,
    RampHold,
    SIFHistory,
    Support,
    render,
    write_state,
)
from skfem_efg.fracture import stress_intensity
from skfem_efg.geometry import Circle, Crack

MAT = Elastic(1.0, 0.3, 1.0)
EFG_ALL = (None, None, None, None)
ISLAND = (0.5, 1.5, None, None)


@pytest.fixture(scope="module")
def ctx():
    m = grid(8, 4)
    fe = Model(m, MAT)
    hy = Model(m, MAT, efg=ISLAND)
    efg = Model(m, MAT, efg=EFG_ALL)
    p = m.p.copy()
    p[0, 3] = np.nan
    cracked = Model(m, MAT, efg=EFG_ALL, cracks=[EDGE])
    return dict(m=m, fe=fe, hy=hy, efg=efg, K=fe.stiffness(), nanmesh=skfem.MeshQuad(p, m.t),
                seam=seam_mesh(m), cracked=cracked)


def seam_mesh(m):
    """``m`` with the vertices on x = 1 duplicated for the cells right of it
    (a seam left unmerged)."""
    seam = np.nonzero(np.isclose(m.p[0], 1.0))[0]
    new = np.full(m.nvertices, -1)
    new[seam] = m.nvertices + np.arange(seam.size)
    t = m.t.copy()
    right = m.p[0, m.t].mean(axis=0) > 1.0
    sub = t[:, right]
    t[:, right] = np.where(new[sub] >= 0, new[sub], sub)
    return skfem.MeshQuad(np.hstack([m.p, m.p[:, seam]]), t)


def right(x):
    return np.isclose(x[0], 2.0)


def bottom(x):
    return np.isclose(x[1], 0.0)


PT = np.array([[1.0], [0.5]])
RIGHT_FACETS = np.nonzero(np.isclose(grid(8, 4).p[0, grid(8, 4).facets].mean(axis=0), 2.0))[0]
EDGE = Crack(np.array([[0.0, 0.5], [0.6, 0.5]]), tips="end")

# id: (call on the fixture dict, regex the message must match)
CASES = {
    "Elastic E < 0": (lambda c: Elastic(-1.0, 0.3), r"Young's modulus E must be > 0, got -1"),
    "Elastic nu = 0.5": (lambda c: Elastic(1.0, 0.5), r"Poisson's ratio nu .* got 0.5"),
    "Elastic E = NaN": (lambda c: Elastic(np.nan, 0.3), r"E must be finite, got nan"),
    "Elastic rho text": (lambda c: Elastic(1.0, 0.3, "heavy"), r"rho must be a real number"),
    "Elastic plane": (lambda c: Elastic(1.0, 0.3, plane="3d"), r"plane must be .* got '3d'"),
    "Elastic thickness 0": (lambda c: Elastic(1.0, 0.3, thickness=0.0), r"thickness must be > 0"),
    "triangle mesh": (lambda c: Model(skfem.MeshTri(), MAT), r"need a skfem.MeshQuad.*MeshTri"),
    "NaN mesh node": (lambda c: Model(c["nanmesh"], MAT), r"non-finite coordinates at nodes \[3\]"),
    "material name": (lambda c: Model(c["m"], "steel"), r"material must be an Elastic"),
    "material gap": (lambda c: Model(c["m"], [(MAT, lambda x: x[0] < 1.0)]),
                     r"no material covers cells \[16,.*\(16 in all\)"),
    "dmax < 0": (lambda c: Model(c["m"], MAT, efg=ISLAND, dmax=-1.0),
                 r"dmax must be a positive number, got -1"),
    "dmax NaN": (lambda c: Model(c["m"], MAT, efg=ISLAND, dmax=np.nan), r"dmax .* got nan"),
    "weight name": (lambda c: Model(c["m"], MAT, efg=ISLAND, weight="gauss"),
                    r"unknown weight 'gauss'"),
    "support shape": (lambda c: Model(c["m"], MAT, efg=ISLAND, support=np.ones((2, 3))),
                      r"support must have shape \(2, 45\) or \(2, 35\), got \(2, 3\)"),
    "efg_gauss 2.5": (lambda c: Model(c["m"], MAT, efg=ISLAND, efg_gauss=2.5),
                      r"Gauss points per direction must be a positive integer, got 2.5"),
    "fe_gauss 0": (lambda c: Model(c["m"], MAT, fe_gauss=0), r"positive integer, got 0"),
    "fe_integration": (lambda c: Model(c["m"], MAT, fe_integration="reduced"),
                       r"fe_integration must be one of .* got 'reduced'"),
    "ramp name": (lambda c: Model(c["m"], MAT, efg=ISLAND, ramp="quadratic"),
                  r"ramp must be one of .* got 'quadratic'"),
    "enrich, no crack": (lambda c: Model(c["m"], MAT, efg=ISLAND, enrich="fleming"),
                         r"enrichment needs cracks"),
    "crack NaN": (lambda c: Crack(np.array([[0.1, 0.5], [np.nan, 0.5]])),
                  r"crack 'crack': non-finite coordinates"),
    "crack not a Crack": (lambda c: Model(c["m"], MAT, efg=EFG_ALL, cracks=["a crack"]),
                          r"cracks must be Crack objects, got str"),
    "crack in FE cells": (lambda c: Model(c["m"], MAT, efg=ISLAND, cracks=[
        Crack(np.array([[0.1, 0.5], [0.3, 0.5]]), name="c1")]), r"crack 'c1' runs through FE"),
    "cavity in FE cells": (lambda c: Model(c["m"], MAT, efg=ISLAND,
                                           cavities=[Circle(0.2, 0.5, 0.1)]),
                           r"cavity reaches FE or interface cells"),
    "circle r < 0": (lambda c: Circle(0, 0, -1), r"positive radius, got -1"),
    "traction of 3": (lambda c: c["hy"].traction(right, (1.0, 2.0, 3.0)),
                      r"traction must be a pair .* shape \(3,\)"),
    "traction NaN": (lambda c: c["hy"].traction(right, lambda x: np.full(x.shape, np.nan)),
                     r"traction has non-finite values"),
    "body force NaN": (lambda c: c["hy"].body_force((np.nan, 0.0)),
                       r"body force has non-finite values"),
    "facet name": (lambda c: c["hy"].traction("top", (0.0, 1.0)),
                   r"traction facets: the mesh has no boundary named 'top'"),
    "pressure inside": (lambda c: c["hy"].pressure(lambda x: np.isclose(x[0], 1.0), 1.0),
                        r"pressure acts on boundary facets only; facets \[.*\] .* are interior"),
    "point outside": (lambda c: c["hy"].point_load(np.array([[5.0], [0.5]]), PT),
                      r"1 point\(s\) lie outside the mesh, e.g. \(5, 0.5\)"),
    "point load shapes": (lambda c: c["hy"].point_load(PT, np.array([1.0, 0.0, 2.0])),
                          r"point_load: forces have shape \(3,\), points \(2, 1\)"),
    "probe point NaN": (lambda c: c["hy"].displacement(np.zeros(c["hy"].N),
                                                       np.array([[np.nan], [0.5]])),
                        r"non-finite points at columns \[0\]"),
    "u wrong length": (lambda c: c["hy"].displacement(np.zeros(7), PT),
                       r"DOF vector must have shape \(90,\), got \(7,\)"),
    "u NaN": (lambda c: c["hy"].stress(np.full(c["hy"].N, np.nan), PT),
              r"DOF vector has non-finite entries at DOFs \[0, 1,"),
    "dofs node -1": (lambda c: c["fe"].dofs(nodes=[-1]), r"node indices out of range \[0, 45\)"),
    "dofs component": (lambda c: c["fe"].dofs(nodes=[0], components="z"),
                       r"components must be 'x', 'y' or 'xy', got 'z'"),
    "dofs of EFG nodes": (lambda c: c["efg"].dofs(facets=bottom), r"are EFG nodes.*fe_edges"),
    "solve f NaN": (lambda c: c["fe"].solve(c["K"], np.full(c["fe"].N, np.nan)),
                    r"K or f has non-finite entries"),
    "solve f shape": (lambda c: c["fe"].solve(c["K"], np.zeros(3)),
                      r"f is \(3,\): expected \(N, N\) and \(N,\)"),
    "solve D range": (lambda c: c["fe"].solve(c["K"], np.zeros(90), D=np.array([10**6])),
                      r"prescribed DOFs out of range \[0, 90\)"),
    "solve unsupported": (lambda c: c["fe"].solve(c["K"], np.ones(90)),
                          r"singular .* rigid-body motion is not constrained"),
    "solve method": (lambda c: c["fe"].solve(c["K"], np.zeros(90), method="gmres"),
                     r"method must be 'direct' or 'cg', got 'gmres'"),
    "solve x NaN": (lambda c: c["fe"].solve(c["K"], np.zeros(90), D=np.arange(4),
                                            x=np.full(90, np.nan)),
                    r"prescribed values x are non-finite at DOFs \[0, 1, 2, 3\]"),
    "Dirichlet method": (lambda c: Dirichlet(c["efg"].efg_boundary(bottom), 0.0, method="magic"),
                         r"unknown method 'magic'"),
    "Dirichlet NaN value": (lambda c: c["efg"].solve(c["efg"].stiffness(), np.zeros(90), bcs=[
        Dirichlet(c["efg"].efg_boundary(bottom), np.nan)]),
        r"prescribed displacement has non-finite values"),
    "Dirichlet off EFG": (lambda c: c["hy"].efg_boundary(bottom),
                          r"facets \[.*\] do not touch the EFG cells"),
    "explicit dt NaN": (lambda c: Explicit.from_model(c["fe"], dt=np.nan),
                        r"time step must be positive, got nan"),
    "explicit K NaN": (lambda c: Explicit(c["K"] * np.nan, c["fe"].mass()),
                       r"K or m has non-finite entries"),
    "explicit mass < 0": (lambda c: Explicit(c["K"], -c["fe"].mass()),
                          r"lumped mass must be positive at DOFs that move; not at DOFs \[0,"),
    "time function text": (lambda c: Explicit.from_model(c["fe"], loads=[
        Load(np.zeros(90), "ramp")]), r"TimeFunction objects or numbers, got str"),
    "ramp time 0": (lambda c: RampHold(0.0), r"ramp time must be positive, got 0"),
    "run 1.5 steps": (lambda c: Explicit.from_model(c["fe"], motions=[Support(
        c["fe"].dofs(nodes=[0]))]).run(steps=1.5), r"number of steps must be a positive integer"),
    "run t_end NaN": (lambda c: Explicit.from_model(c["fe"], motions=[Support(
        c["fe"].dofs(nodes=[0]))]).run(t_end=np.nan), r"duration must be positive, got nan"),
    "history quantity": (lambda c: PointHistory(c["hy"], PT, ("w",)),
                         r"unknown quantities \['w'\]"),
    "history outside": (lambda c: PointHistory(c["hy"], np.array([[9.0], [0.5]])),
                        r"lie outside the mesh, e.g. \(9, 0.5\)"),
    "recorder every 0": (lambda c: EnergyHistory(every=0), r"every must be a positive integer"),
    "SIF domain d < 0": (lambda c: stress_intensity(Model(c["m"], MAT, efg=EFG_ALL, cracks=[EDGE]),
                                                    np.zeros(90), EDGE, d=-0.1),
                         r"domain half side d must be positive, got -0.1"),
    "cracks meeting": (lambda c: Model(c["m"], MAT, efg=EFG_ALL, cracks=[
        Crack(np.array([[0.2, 0.5], [1.0, 0.5]]), name="a"),
        Crack(np.array([[0.6, 0.2], [0.6, 0.5]]), name="b")]), r"cracks 'a' and 'b' overlap"),
    "crack folds back": (lambda c: Crack(np.array([[0.0, 0.5], [0.8, 0.5], [0.4, 0.5]]),
                                         name="f"),
                         r"crack 'f' folds back on itself at vertex 1 \(0.8, 0.5\)"),
    "SIF crack not in model": (lambda c: stress_intensity(c["cracked"], np.zeros(90), Crack(
        np.array([[0.0, 0.25], [0.6, 0.25]]), tips="end", name="other")),
        r"crack 'other' is not in the model; its cracks are \['crack'\]"),
    "SIF crack moved": (lambda c: stress_intensity(c["cracked"], np.zeros(90), Crack(
        np.array([[0.0, 0.5], [0.7, 0.5]]), tips="end")),
        r"crack 'crack' is not the model's crack of that name"),
    "SIF crack, no cracks": (lambda c: stress_intensity(c["efg"], np.zeros(90), EDGE),
                             r"crack 'crack' is not in the model; its cracks are \[\]"),
    "SIF domain empty": (lambda c: stress_intensity(c["cracked"], np.zeros(90), EDGE, d=1e-4),
                         r"J-domain of crack 'crack' \(end tip, d = 0.0001\) holds no "
                         r"integration point"),
    "SIF domain, other crack": (lambda c: stress_intensity(Model(c["m"], MAT, efg=EFG_ALL, cracks=[
        EDGE, Crack(np.array([[0.8, 0.2], [0.8, 0.4]]), name="b")]), np.zeros(90), EDGE, d=0.35),
        r"J-domain of crack 'crack' \(end tip, d = 0.35\) reaches crack 'b'"),
    "SIF domain, cavity": (lambda c: stress_intensity(Model(
        c["m"], MAT, efg=EFG_ALL, cracks=[EDGE], cavities=[Circle(0.6, 0.75, 0.05)]),
        np.zeros(90), EDGE, d=0.35), r"\(end tip, d = 0.35\) enters a cavity"),
    "cracks share a name": (lambda c: Model(c["m"], MAT, efg=EFG_ALL, cracks=[
        EDGE, Crack(np.array([[1.2, 0.3], [1.6, 0.3]]), tips="both")]),
        r"cracks \[0, 1\] are all named 'crack': give each crack a name of its own"),
    "EFGBasis crack off the mesh": (lambda c: EFGBasis(c["m"], cracks=[
        Crack(np.array([[20.0, 5.0], [26.0, 5.0]]), tips="end")]),
        r"crack 'crack' \(x 20 … 26, y 5 … 5\) meets none of the basis's cells"),
    "EFGBasis cavity over all": (lambda c: EFGBasis(c["m"], cavities=[Circle(1.0, 0.5, 5.0)]),
                                 r"the cavities hold every node of the basis"),
    "SIF u shape": (lambda c: stress_intensity(c["cracked"], np.zeros(7), EDGE),
                    r"u must be a DOF vector of shape \(90,\), got shape \(7,\)"),
    "growth d too large": (lambda c: CrackGrowth(c["cracked"], K_Ic=1.0, d=3.0),
                           r"J-domain of crack 'crack' \(end tip, d = 3\) leaves the body"),
    "crack tip on the boundary": (lambda c: Model(c["m"], MAT, efg=EFG_ALL, cracks=[
        Crack(np.array([[0.0, 0.5], [0.6, 0.5]]), tips="both")]),
        r"crack 'crack': its start tip at \(0, 0.5\) lies on the body's boundary or outside; "
        r"a crack's mouth is not a tip .* give tips='end'"),
    "efg_gauss 1": (lambda c: Model(c["m"], MAT, efg=ISLAND, efg_gauss=1),
                    r"efg_gauss = 1: one Gauss point per direction cannot integrate"),
    "EFGBasis intorder 1": (lambda c: EFGBasis(c["m"], intorder=1),
                            r"intorder = 1 puts one Gauss point in a cell"),
    "update_cracks mass shape": (lambda c: Model(c["m"], MAT, efg=EFG_ALL, cracks=[EDGE])
                                 .update_cracks([EDGE], K=None, m=np.ones(3)),
                                 r"update_cracks: m must be the model's lumped mass of shape "
                                 r"\(90,\), got shape \(3,\)"),
    "update_cracks dense K": (lambda c: Model(c["m"], MAT, efg=EFG_ALL, cracks=[EDGE])
                              .update_cracks([EDGE], K=np.eye(90)),
                              r"update_cracks: K must be the model's sparse \(90, 90\) "
                              r"stiffness, got ndarray"),
    "traction scalar callable": (lambda c: c["fe"].traction(right, lambda x: x[0]),
                                 r"traction: the callable must return both components, shape "
                                 r"\(2, 4, 4\) like its argument x \(or a pair\), got shape "
                                 r"\(4, 4\)"),
    "pressure vector callable": (lambda c: c["fe"].pressure(right, lambda x: np.ones_like(x)),
                                 r"pressure: the callable must return one value per point, "
                                 r"shape \(4, 4\) \(like x\[0\]\), got shape \(2, 4, 4\)"),
    "facets twice": (lambda c: c["fe"].traction(np.r_[RIGHT_FACETS, RIGHT_FACETS], (1.0, 0.0)),
                     r"traction facets: facets \[.*\] are listed more than once"),
    "facets float": (lambda c: c["fe"].traction(RIGHT_FACETS + 0.5, (1.0, 0.0)),
                     r"traction facets: facet indices must be integers, got float64 values"),
    "traction no facets": (lambda c: c["fe"].traction([], (1.0, 0.0)),
                           r"traction: the facets \[\] select none"),
    "nodes 0/1 integers": (lambda c: c["fe"].dofs(nodes=np.r_[np.ones(5, int), np.zeros(40, int)]),
                           r"nodes \[0, 1\] are listed more than once: an integer array is "
                           r"read as vertex indices"),
    "cells 0/1 integers": (lambda c: Model(c["m"], MAT, efg=np.r_[np.ones(16, int),
                                                                  np.zeros(16, int)]),
                           r"efg: cells \[0, 1\] are listed more than once: an integer array "
                           r"is read as cell indices"),
    "dofs callable floats": (lambda c: c["fe"].dofs(nodes=lambda x: x[0]),
                             r"nodes: the callable must return a boolean array of shape \(45,\)"),
    "cavity off the body": (lambda c: Model(c["m"], MAT, efg=EFG_ALL,
                                            cavities=[Circle(50.0, 50.0, 0.1)]),
                            r"cavity 0 \(Circle, box x 49.9 … 50.1, y 49.9 … 50.1\) meets "
                            r"none of the cells"),
    "mass lumped text": (lambda c: c["fe"].mass(lumped="no"),
                         r"lumped must be True or False, got 'no'"),
    "planes mixed": (lambda c: Model(c["m"], [(Elastic(1.0, 0.3, plane="stress"), (None, 1.0, None,
                                                                               None)),
                                              (Elastic(1.0, 0.3, plane="strain"), (1.0, None,
                                                                               None, None))]),
                     r"material\[1\] is plane strain, material\[0\] plane stress"),
    "write_state time NaN": (lambda c: write_state("/tmp/never.pvd", c["fe"], np.zeros(90),
                                                   time=np.nan),
                             r"time must be a finite number \(s\), got nan"),
    "render NaN u": (lambda c: render("/tmp/never.png", c["fe"], np.full(90, np.nan)),
                     r"u has non-finite values at 90 of its 90 DOFs: nothing to render"),
    "SIF crack name unknown": (lambda c: stress_intensity(c["cracked"], np.zeros(90), "edge"),
                               r"crack: no crack named 'edge'; the model's cracks are \['crack'\]"),
    "SIFHistory tips not pairs": (lambda c: SIFHistory(c["cracked"], [EDGE]),
                                  r"tips must be \(crack, which\) pairs"),
    "growth tips not pairs": (lambda c: CrackGrowth(c["cracked"], K_Ic=1.0, tips=[EDGE]),
                              r"tips must be \(crack name, which\) pairs"),
    "seam unmerged": (lambda c: Model(c["seam"], MAT, efg=EFG_ALL),
                      r"mesh vertices \[\(20, 45\), .* coincide .* merge them"),
    "Elastic E = True": (lambda c: Elastic(True, 0.3),
                         r"Elastic: E must be a real number, got True"),
    "Elastic E text": (lambda c: Elastic("3.5", 0.3),
                       r"Elastic: E must be a real number, got '3.5'"),
    "dmax text": (lambda c: Model(c["m"], MAT, efg=ISLAND, dmax="3.5"),
                  r"dmax must be a real number, got '3.5'"),
    "EFGBasis dmax text": (lambda c: EFGBasis(c["m"], dmax="3.5"),
                           r"dmax must be a real number, got '3.5'"),
    "EFGBasis intorder 0": (lambda c: EFGBasis(c["m"], intorder=0),
                            r"intorder .* must be a positive integer, got 0"),
    "EFGBasis intorder -2": (lambda c: EFGBasis(c["m"], intorder=-2),
                             r"intorder .* must be a positive integer, got -2"),
    "efg_gauss True": (lambda c: Model(c["m"], MAT, efg=ISLAND, efg_gauss=True),
                       r"efg_gauss: .* must be a positive integer, got True"),
    "cond_max text": (lambda c: Model(c["m"], MAT, efg=ISLAND, cond_max="1e12"),
                      r"cond_max must be a real number, got '1e12'"),
    "circle r = True": (lambda c: Circle(0, 0, True), r"circle cavity: r must be a real number"),
    "EFG box outside": (lambda c: Model(c["m"], MAT, efg=(5.0, 6.0, None, None)),
                        r"efg: the region \(5.0, 6.0, None, None\) selects no cells"),
    "material selects nothing": (lambda c: Model(c["m"], [(MAT, (5.0, 6.0, None, None)),
                                                          (MAT, EFG_ALL)]),
                                 r"material\[0\] region selects no cells"),
    "interface selects nothing": (lambda c: Model(c["m"], MAT, efg=EFG_ALL,
                                                  interface=(5.0, 6.0, None, None)),
                                  r"interface: the region .* selects no cells"),
    "fe_edges select nothing": (lambda c: Model(c["m"], MAT, efg=EFG_ALL,
                                                fe_edges=lambda x: x[0] > 9.0),
                                r"fe_edges: <lambda> selects no boundary facet"),
    "dofs float nodes": (lambda c: c["fe"].dofs(nodes=[0.7]),
                         r"nodes must be vertex indices or a boolean mask, got float64"),
    "dofs mask shape": (lambda c: c["fe"].dofs(nodes=np.ones(3, dtype=bool)),
                        r"a boolean node mask must have shape \(45,\), got \(3,\)"),
    "Dirichlet factor text": (lambda c: Dirichlet(c["efg"].efg_boundary(bottom), 0.0,
                                                  method="penalty", factor="1e3"),
                              r"factor must be a real number, got '1e3'"),
    "Dirichlet components 0.7": (lambda c: Dirichlet(c["efg"].efg_boundary(bottom), 0.0,
                                                     components=[0.7]),
                                 r"components must be 'x', 'y', 'xy' or indices in \(0, 1\)"),
    "region box text": (lambda c: Model(c["m"], MAT, efg=("0.5", 1.5, None, None)),
                        r"efg: box \('0.5', 1.5, None, None\) must be a real number, got '0.5'"),
}


@pytest.mark.parametrize("case", list(CASES))
def test_bad_input_is_a_clear_value_error(ctx, case):
    call, message = CASES[case]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        with pytest.raises(ValueError, match=message):
            call(ctx)


def test_the_table_in_the_docs_lists_every_case():
    """docs/robustness.md names every case of this module, and no more."""
    from pathlib import Path

    doc = (Path(__file__).resolve().parents[1] / "docs" / "robustness.md").read_text()
    rows = [ln.split("|")[1].strip().strip("`") for ln in doc.splitlines()
            if ln.startswith("| `") and ln.count("|") >= 4]
    assert sorted(rows) == sorted(CASES), set(rows) ^ set(CASES)
    assert len(CASES) >= 25


def test_a_boolean_node_mask_selects_its_nodes(ctx):
    """dofs(nodes=mask) takes the mask's nodes (it used to read True/False as nodes 1/0)."""
    fe, m = ctx["fe"], ctx["m"]
    left = np.isclose(m.p[0], 0.0)
    assert np.array_equal(fe.dofs(nodes=left), fe.dofs(nodes=np.nonzero(left)[0]))


def test_no_nan_reaches_results_from_a_valid_but_singular_setup(ctx):
    """A load on an unsupported body is refused rather than solved to NaN;
    a supported one gives finite displacement, strain and stress."""
    fe, K = ctx["fe"], ctx["K"]
    f = fe.traction(right, (1.0, 0.0))
    with pytest.raises(ValueError, match="singular"):
        fe.solve(K, f)
    D = fe.dofs(facets=lambda x: np.isclose(x[0], 0.0))
    u = fe.solve(K, f, D=D)
    for val in (u, fe.displacement(u, PT), fe.strain(u, PT), fe.stress(u, PT),
                fe.nodal_values(u)):
        assert np.all(np.isfinite(val))

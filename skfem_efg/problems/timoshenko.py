"""Timoshenko cantilever (REFERENCES §7): exact solution, FE and EFG runs.

Plane stress, unit thickness, x ∈ [0, L], y ∈ [−D/2, D/2]; the exact
displacement is imposed on x = 0 (it is not zero there) and the exact
traction t = σ·n on x = L (parabolic shear). Errors are the relative
energy norm √(½∫(ε−ε_h)ᵀD(ε−ε_h)dΩ) / √(½∫εᵀDε dΩ).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import skfem
from numpy import ndarray
from skfem.helpers import dot
from skfem.models.elasticity import linear_elasticity

from ..boundary import Dirichlet
from ..materials import Elastic
from ..model import Model
from ..solvers.static import solve


@dataclass(frozen=True)
class Cantilever:
    """Geometry, material and load of the benchmark (defaults: L = 48,
    D = 12, E = 3e7, ν = 0.3, P = 1000: tip deflection 8.9e-3).
    ``plane="strain"`` gives the plane-strain solution (E, ν replaced by
    E/(1 − ν²), ν/(1 − ν) in the displacement; the stress is the same)."""

    L: float = 48.0
    D: float = 12.0
    E: float = 3e7
    nu: float = 0.3
    P: float = 1000.0
    plane: str = "stress"

    def __post_init__(self):
        if self.plane not in ("stress", "strain"):
            raise ValueError(f"Cantilever: plane must be 'stress' or 'strain', got "
                             f"{self.plane!r}")

    @property
    def I(self) -> float:  # noqa: E743
        return self.D**3 / 12.0

    @property
    def material(self) -> Elastic:
        return Elastic(self.E, self.nu, 1.0, plane=self.plane)

    def displacement(self, x: ndarray) -> ndarray:
        """Exact (u_x, u_y) at points x (2, ...)."""
        X, Y = x[0], x[1]
        L, D, E, nu, P, I = self.L, self.D, self.E, self.nu, self.P, self.I
        if self.plane == "strain":
            E, nu = E / (1.0 - nu**2), nu / (1.0 - nu)
        ux = -P * Y / (6 * E * I) * ((6 * L - 3 * X) * X + (2 + nu) * (Y**2 - D**2 / 4))
        uy = P / (6 * E * I) * (3 * nu * Y**2 * (L - X) + (4 + 5 * nu) * D**2 * X / 4
                                + (3 * L - X) * X**2)
        return np.array([ux, uy])

    def stress(self, x: ndarray) -> ndarray:
        """Exact Voigt stress (σ_xx, σ_yy, σ_xy) at points x (2, ...)."""
        X, Y = x[0], x[1]
        sxx = -self.P * (self.L - X) * Y / self.I
        sxy = self.P / (2 * self.I) * (self.D**2 / 4 - Y**2)
        return np.array([sxx, 0.0 * sxx, sxy])

    def strain(self, x: ndarray) -> ndarray:
        """Exact Voigt strain (ε_xx, ε_yy, γ_xy) = D⁻¹σ."""
        C = np.linalg.inv(self.material.D)
        return np.einsum("ij,j...->i...", C, self.stress(x))

    def traction_right(self, x: ndarray) -> ndarray:
        """t = σ·n on x = L (n = e_x): (σ_xx, σ_xy) = (0, σ_xy)."""
        s = self.stress(x)
        return np.array([s[0], s[2]])

    @property
    def tip_deflection(self) -> float:
        return float(self.displacement(np.array([self.L, 0.0]))[1])

    def mesh(self, nx: int, ny: int, perturb: float = 0.0, seed: int = 0) -> skfem.MeshQuad:
        """nx × ny Q4 cells with boundaries 'left', 'right'; ``perturb``
        moves interior nodes randomly by up to that fraction of the spacing."""
        if nx < 1 or ny < 1:
            raise ValueError(f"need at least one cell each way, got {nx} × {ny}")
        m = skfem.MeshQuad.init_tensor(np.linspace(0, self.L, nx + 1),
                                       np.linspace(-self.D / 2, self.D / 2, ny + 1))
        if perturb:
            p = m.p.copy()
            h = np.array([[self.L / nx], [self.D / ny]])
            rng = np.random.default_rng(seed)
            inner = np.setdiff1d(np.arange(m.nvertices), m.boundary_nodes())
            p[:, inner] += perturb * h * rng.uniform(-1, 1, (2, inner.size))
            m = skfem.MeshQuad(p, m.t)
        return m.with_boundaries({
            "left": lambda x: np.isclose(x[0], 0.0),
            "right": lambda x: np.isclose(x[0], self.L),
        })


@dataclass
class Result:
    """One run: DOF vector, bases and error measures, run times in s."""

    kind: str
    nx: int
    ny: int
    u: ndarray
    basis: object
    energy_error: float
    tip_error: float
    times: dict = field(default_factory=dict)

    @property
    def ndofs(self) -> int:
        return int(self.u.size)

    @property
    def time(self) -> float:
        return float(sum(self.times.values()))


def _energy_terms(basis, u: ndarray, problem: Cantilever) -> tuple[float, float]:
    """(∫(ε−ε_h)ᵀD(ε−ε_h), ∫εᵀDε) over a basis's cells and quadrature."""
    g = basis.interpolate(u).grad
    eh = np.array([g[0, 0], g[1, 1], g[0, 1] + g[1, 0]])
    e = problem.strain(np.asarray(basis.global_coordinates()))
    D = problem.material.D
    de = e - eh
    return (float(np.einsum("igq,ij,jgq,gq->", de, D, de, basis.dx)),
            float(np.einsum("igq,ij,jgq,gq->", e, D, e, basis.dx)))


def energy_error(basis: skfem.AbstractBasis, u: ndarray, problem: Cantilever) -> float:
    """Relative energy-norm error of u on ``basis`` (FE or EFG) against the
    exact strain, with the basis's own quadrature."""
    num, den = _energy_terms(basis, u, problem)
    return float(np.sqrt(num / den))


def solve_fe(nx: int, ny: int, problem: Cantilever = Cantilever(), intorder: int = 2,
             error_intorder: int = 7, mesh: skfem.MeshQuad | None = None) -> Result:
    """scikit-fem Q4 run: exact u at the left nodes, exact traction on the right."""
    mat = problem.material
    m = problem.mesh(nx, ny) if mesh is None else mesh
    times = {}
    t0 = time.perf_counter()
    e = skfem.ElementVector(skfem.ElementQuad1())
    ib = skfem.Basis(m, e, intorder=intorder)
    fb = skfem.FacetBasis(m, e, facets=m.boundaries["right"], intorder=7)
    K = skfem.asm(linear_elasticity(mat.lam, mat.mu), ib)

    @skfem.LinearForm
    def traction(v, w):
        return dot(problem.traction_right(w.x), v)

    f = skfem.asm(traction, fb)
    times["assemble"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    D = ib.get_dofs("left").all()
    x = problem.displacement(ib.doflocs)[np.arange(ib.N) % 2, np.arange(ib.N)]
    u = skfem.solve(*skfem.condense(K, f, D=D, x=x))
    times["solve"] = time.perf_counter() - t0
    eb = skfem.Basis(m, e, intorder=error_intorder)
    tip = _tip(ib, u, problem)
    return Result("FE", nx, ny, u, ib, energy_error(eb, u, problem),
                  abs(tip / problem.tip_deflection - 1), times)


def _tip(basis, u, problem):
    x = np.array([[problem.L - 1e-12 * problem.L], [0.0]])
    return float((basis.probes(x) @ u)[1])


def solve_efg(nx: int, ny: int, problem: Cantilever = Cantilever(), bc: str = "lagrange",
              dmax: float = 3.5, intorder: int = 7, weight: str = "cubic-tensor",
              fast: bool = True, factor: float | None = None,
              mesh: skfem.MeshQuad | None = None) -> Result:
    """Pure-EFG run: exact u on x = 0 by ``bc`` ("lagrange", "nitsche",
    "penalty"), exact traction on x = L, background cells = the Q4 mesh."""
    # the EFG modules load numba: the FE runs of this module do without them
    from ..assembly import stiffness
    from ..bases import EFGBasis, EFGFacetBasis

    mat = problem.material
    m = problem.mesh(nx, ny) if mesh is None else mesh
    times = {}
    t0 = time.perf_counter()
    efg = EFGBasis(m, dmax=dmax, intorder=intorder, weight=weight)
    right = EFGFacetBasis(efg, facets=m.boundaries["right"])
    left = EFGFacetBasis(efg, facets=m.boundaries["left"])
    times["shape functions"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    if fast:
        K = stiffness(efg, mat)
    else:
        K = skfem.asm(linear_elasticity(mat.lam, mat.mu), efg)

    @skfem.LinearForm
    def traction(v, w):
        return dot(problem.traction_right(w.x), v)

    f = skfem.asm(traction, right)
    times["assemble"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    cond = Dirichlet(left, value=problem.displacement, components="xy", method=bc,
                     material=mat, factor=factor)
    u = solve(K, f, bcs=[cond])
    times["solve"] = time.perf_counter() - t0
    tip = float(efg.displacement(u, np.array([[problem.L], [0.0]]))[1, 0])
    return Result("EFG", nx, ny, np.asarray(u), efg, energy_error(efg, u, problem),
                  abs(tip / problem.tip_deflection - 1), times)


def model_energy_error(model: Model, u: ndarray, problem: Cantilever,
                       fe_intorder: int = 7) -> float:
    """Relative energy-norm error of a :class:`~skfem_efg.Model` solution,
    summed over its FE (re-integrated at ``fe_intorder``), EFG and interface
    cells."""
    bases = [b for b in (model.efg, model.efg_cut, model.interface) if b is not None]
    if model.fe is not None:
        bases.append(skfem.Basis(model.mesh, model.fe.elem, elements=model.fe.tind,
                                 intorder=fe_intorder))
    num, den = np.sum([_energy_terms(b, u, problem) for b in bases], axis=0)
    return float(np.sqrt(num / den))


def solve_model(nx: int, ny: int, efg: Any, problem: Cantilever = Cantilever(),
                ramp: str = "linear", dmax: float = 3.5, mesh: skfem.MeshQuad | None = None,
                **model_kw: Any) -> Result:
    """A :class:`~skfem_efg.Model` run (any partition): exact u on x = 0 (at
    the nodes where they are FE nodes, else by Lagrange multipliers on the
    EFG edge), exact traction on x = L through :meth:`Model.traction`."""
    m = problem.mesh(nx, ny) if mesh is None else mesh
    times = {}
    t0 = time.perf_counter()
    model = Model(m, problem.material, efg=efg, ramp=ramp, dmax=dmax, **model_kw)
    times["shape functions"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    K = model.stiffness()
    f = model.traction("right", problem.traction_right)
    times["assemble"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    left = np.unique(m.facets[:, m.boundaries["left"]])
    if model.partition.fe_node[left].all():
        u = model.solve(K, f, D=model.dofs(facets="left"),
                        x=problem.displacement(m.p).T.ravel())
    else:  # EFG reaches x = 0: Lagrange multipliers there
        bc = Dirichlet(model.efg_boundary("left"), problem.displacement)
        u = model.solve(K, f, bcs=[bc])
    times["solve"] = time.perf_counter() - t0
    tip = float(model.displacement(u, np.array([[problem.L], [0.0]]))[1, 0])
    kind = "FE" if efg is None else "hybrid"
    r = Result(kind, nx, ny, np.asarray(u), model, model_energy_error(model, u, problem),
               abs(tip / problem.tip_deflection - 1), times)
    return r


def cantilever_scene(params: dict, folder: str | Path) -> dict:
    """Study scene (see :mod:`skfem_efg.studies`): the default cantilever
    with parameters ``method`` ("FE", "EFG" or "hybrid"; default "EFG"),
    ``nx`` (cells along L, required), ``ny`` (cells across D, default
    nx/4), ``dmax`` (3.5), ``bc`` ("lagrange", "nitsche", "penalty"; EFG),
    ``intorder`` (EFG Gauss order, 7), ``efg_from``, ``efg_to`` (hybrid:
    EFG for efg_from·L ≤ x ≤ efg_to·L, default 1/3 … 2/3, FE at both ends).

    Metrics: ``energy_error`` (relative energy norm against the exact
    solution, REFERENCES §7), ``tip_error``, ``ndofs``, ``solve_time_s``.
    Artefact ``u.npy`` (the DOF vector).
    """
    known = {"method", "nx", "ny", "dmax", "bc", "intorder", "efg_from", "efg_to"}
    unknown = set(params) - known
    if unknown:
        raise ValueError(f"cantilever_scene: unknown parameters {sorted(unknown)}; "
                         f"known {sorted(known)}")
    if "nx" not in params:
        raise ValueError("cantilever_scene needs parameter 'nx' (cells along L)")
    nx = int(params["nx"])
    ny = int(params.get("ny", max(1, nx // 4)))
    method = params.get("method", "EFG")
    dmax = float(params.get("dmax", 3.5))
    if method == "FE":
        r = solve_fe(nx, ny)
    elif method == "EFG":
        r = solve_efg(nx, ny, bc=params.get("bc", "lagrange"), dmax=dmax,
                      intorder=int(params.get("intorder", 7)))
    elif method == "hybrid":
        problem = Cantilever()
        region = (float(params.get("efg_from", 1 / 3)) * problem.L,
                  float(params.get("efg_to", 2 / 3)) * problem.L, None, None)
        r = solve_model(nx, ny, region, problem, dmax=dmax)
    else:
        raise ValueError(f"method must be 'FE', 'EFG' or 'hybrid', got {method!r}")
    np.save(Path(folder) / "u.npy", r.u)
    return {"energy_error": r.energy_error, "tip_error": r.tip_error, "ndofs": r.ndofs,
            "solve_time_s": r.time}

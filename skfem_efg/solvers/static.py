"""Static linear solve with essential conditions of every kind.

``solve(K, f, bcs=[...], D=dofs, x=values)``: nodal DOFs D (FE nodes) are
eliminated as scikit-fem's ``condense`` does; EFG :class:`Dirichlet`
conditions add Nitsche/penalty terms or Lagrange-multiplier rows; DOFs
that no basis touches (empty rows and columns) are left at zero.
"""

from __future__ import annotations

import warnings
from collections.abc import Iterable

import numpy as np
from numpy import ndarray
from scipy.sparse import bmat, csr_matrix, diags, spmatrix
from scipy.sparse.linalg import MatrixRankWarning, cg, spsolve


class SolveResult(ndarray):
    """The displacement vector, with ``.multipliers`` (Lagrange) attached."""

    multipliers: ndarray | None = None


def solve(K: spmatrix | ndarray, f: ndarray, bcs: Iterable = (), D: ndarray | None = None,
          x: ndarray | None = None, method: str = "direct", tol: float = 1e-10,
          maxiter: int | None = None) -> SolveResult:
    """Solve K u = f subject to the conditions.

    K : (N, N) sparse stiffness; f : (N,) load; bcs : :class:`Dirichlet`
    conditions on EFG facets; D : DOFs with prescribed values (FE nodes),
    x : (N,) array holding those values (zero by default).
    method : "direct" (SuperLU) or "cg" (Jacobi-preconditioned conjugate
    gradients to relative residual ``tol``; symmetric positive definite
    systems only, so no Lagrange conditions; EFG stiffnesses are badly
    conditioned and converge slowly).
    Returns u (N,); for Lagrange conditions ``u.multipliers`` holds λ
    (the reaction tractions at the multiplier vertices).
    """
    if method not in ("direct", "cg"):
        raise ValueError(f"method must be 'direct' or 'cg', got {method!r}")
    K = csr_matrix(K, dtype=float)
    f = np.asarray(f, dtype=float).copy()
    N = K.shape[0]
    if K.shape != (N, N) or f.shape != (N,):
        raise ValueError(f"K is {K.shape} and f is {f.shape}: expected (N, N) and (N,)")
    if not np.all(np.isfinite(f)) or not np.all(np.isfinite(K.data)):
        raise ValueError("K or f has non-finite entries")
    K, f, G, q = _conditions(K, f, bcs)
    u, fixed = _prescribed(N, D, x)
    used = (np.diff(K.indptr) > 0) | (np.diff(G.tocsc().indptr) > 0)
    free = np.nonzero(used & ~fixed)[0]
    rhs = f - K @ u
    q = q - G @ u
    Kff = K[free][:, free]
    if method == "cg":
        if G.shape[0]:
            raise ValueError("CG needs a symmetric positive definite system: Lagrange "
                             "conditions make a saddle point; use method='direct' or Nitsche")
        u[free], iterations = _solve_cg(Kff, rhs[free], tol, maxiter or 10 * free.size)
        out = u.view(SolveResult)
        out.multipliers = None
        out.iterations = iterations
        return out
    sol = _solve_direct(Kff, G[:, free] if G.shape[0] else None, rhs[free], q)
    u[free] = sol[: free.size]
    out = u.view(SolveResult)
    out.multipliers = sol[free.size:] if G.shape[0] else None
    return out


def _conditions(K, f: ndarray, bcs: Iterable):
    """K and f with the Nitsche/penalty terms added, and the Lagrange
    constraints G u = q stacked (G (m, N) CSR, q (m,))."""
    Gs, qs = [], []
    for bc in bcs:
        if bc.method == "lagrange":
            G, q = bc.constraint()
            Gs.append(G)
            qs.append(q)
        else:
            Kb, fb = bc.terms()
            K = K + Kb
            f = f + fb
    N = K.shape[0]
    G = csr_matrix(np.zeros((0, N))) if not Gs else csr_matrix(bmat([[g] for g in Gs]))
    q = np.concatenate(qs) if qs else np.zeros(0)
    return K, f, G, q


def _prescribed(N: int, D: ndarray | None, x: ndarray | None) -> tuple[ndarray, ndarray]:
    """u (N,) holding the prescribed values x[D] (zero elsewhere) and the
    mask (N,) of the prescribed DOFs."""
    u = np.zeros(N)
    if x is not None:
        x = np.asarray(x, dtype=float)
        if x.shape != (N,):
            raise ValueError(f"x must have shape ({N},), got {x.shape}")
    fixed = np.zeros(N, dtype=bool)
    if D is not None:
        D = np.asarray(D, dtype=np.int64).ravel()
        if D.size and (D.min() < 0 or D.max() >= N):
            raise ValueError(f"prescribed DOFs out of range [0, {N})")
        fixed[D] = True
        if x is not None:
            bad = np.nonzero(fixed & ~np.isfinite(x))[0]
            if bad.size:
                raise ValueError(f"prescribed values x are non-finite at DOFs "
                                 f"{bad[:10].tolist()} ({bad.size} in all)")
            u[fixed] = x[fixed]
    return u, fixed


def _solve_cg(Kff, b: ndarray, tol: float, maxiter: int) -> tuple[ndarray, int]:
    """Jacobi-preconditioned CG on the free DOFs: (solution, iterations)."""
    d = Kff.diagonal()
    if np.any(d <= 0):
        raise ValueError("CG needs a positive diagonal")
    it = [0]

    def count(_: ndarray) -> None:
        it[0] += 1

    sol, info = cg(Kff, b, rtol=tol, atol=0.0, maxiter=maxiter, M=diags(1.0 / d),
                   callback=count)
    if info != 0 or not np.all(np.isfinite(sol)):
        raise ValueError(f"CG did not converge to {tol:g} in {it[0]} iterations "
                         f"(info {info}); use method='direct'")
    return sol, it[0]


def _solve_direct(Kff, Gf, b: ndarray, q: ndarray) -> ndarray:
    """SuperLU on the free DOFs, with the multiplier rows Gf (or None):
    the solution (then λ); ValueError for a singular or ill-conditioned
    system (a residual above 1e-6 relative)."""
    with warnings.catch_warnings():
        warnings.simplefilter("error", MatrixRankWarning)
        try:
            if Gf is not None:
                A = bmat([[Kff, Gf.T], [Gf, None]], format="csc")
                sol = spsolve(A, np.concatenate([b, q]))
            else:
                sol = np.atleast_1d(spsolve(Kff.tocsc(), b))
        except MatrixRankWarning:
            sol = np.array([np.nan])
    if np.all(np.isfinite(sol)):
        rhs = np.concatenate([b, q])
        r = (A @ sol if Gf is not None else Kff @ sol) - rhs
        bad = np.linalg.norm(r) > 1e-6 * max(np.linalg.norm(rhs), 1e-300)
    else:
        bad = True
    if bad:
        raise ValueError("the linear system is singular or too ill-conditioned to solve: "
                         "some rigid-body motion is not constrained (check the boundary "
                         "conditions)")
    return sol

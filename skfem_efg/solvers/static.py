"""Static linear solve with essential conditions of every kind.

``solve(K, f, bcs=[...], D=dofs, x=values)``: nodal DOFs D (FE nodes) are
eliminated as scikit-fem's ``condense`` does; EFG :class:`Dirichlet`
conditions add Nitsche/penalty terms or Lagrange-multiplier rows; DOFs
that no basis touches (empty rows and columns) are left at zero.

A direct solve refuses a rigid-body motion the conditions leave free, also
when the load does no work on it (SuperLU then factors the singular matrix
on a round-off pivot and returns an arbitrary multiple of the motion). It
factors the Jacobi-scaled system Â = S⁻¹ A S⁻¹ (unit diagonal, multiplier
rows of unit norm) and does one step of inverse iteration from a fixed
random vector: ‖Â y‖ / ‖y‖ below ``NEAR_SINGULAR`` sends it to a block
inverse iteration for the near-null space. Of the motions there, those
with no energy in K alone (below ``RIGID``) are rigid motions or, with
large EFG supports, coefficient patterns the MLS smooths to a zero field
(harmless: the displacement field is unique). A translation is recognised
by its pattern (1 on every x or y DOF of a connected part), a rotation by
turning the motion by 90° at every node: a rotation becomes a uniform
dilatation, with energy (above ``ROTATION``); a zero field stays without.
Only rigid motions are refused, named per part of the body; a system that
is merely ill-conditioned (a large penalty, over-constraining multipliers,
d_max 6) is solved. The check costs a pair of triangular solves (16 ms on
top of 230 ms for the FE model of 100 × 100 nodes, 23 ms on 1.1 s hybrid).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np
from numpy import ndarray
from scipy.sparse import bmat, csr_matrix, diags, identity, spmatrix
from scipy.sparse.csgraph import connected_components
from scipy.sparse.linalg import cg, splu

#: ‖Â y‖ / ‖y‖ below which the near-null space is examined: a free motion
#: gives 3e-16 .. 4e-13 (EFG, Lagrange, 100 × 100 nodes), the least of the
#: constrained systems of the tests 2.7e-10 (d_max 6); measured 2026-12-25
NEAR_SINGULAR = 1e-10
#: ‖D₀^-½ K₀ w‖ / ‖D₀^½ w‖ (K₀ without the conditions, D₀ its diagonal) below
#: which a near-null motion w has no energy: rigid motions 3e-16 .. 3e-12
#: (d_max 6), and the zero-field patterns of d_max 6 (1e-11 and up, told
#: apart by ROTATION); constrained soft modes 1e-8 and up (penalty 1e8: 3e-5)
RIGID = 1e-10
#: (Jw)ᵀK₀(Jw) / (Jw)ᵀD₀(Jw) of such a motion turned by 90° above which it
#: is a rotation: a rotation gives about 1/N (4e-4 at 20 000 DOFs), a zero
#: field 1e-12 and below
ROTATION = 1e-9


class SolveResult(ndarray):
    """The displacement vector, with ``.multipliers`` (Lagrange) attached."""

    multipliers: ndarray | None = None


@dataclass
class _Layout:
    """Where the free DOFs sit, for naming a free motion: K0 (N, N) the
    stiffness without the conditions, free (n,) the global index of each
    unknown, used (N,) the DOFs a basis touches, given: the constraints in
    words."""

    K0: csr_matrix
    free: ndarray
    used: ndarray
    given: str


def solve(K: spmatrix | ndarray, f: ndarray, bcs: Iterable = (), D: ndarray | None = None,
          x: ndarray | None = None, method: str = "direct", tol: float = 1e-10,
          maxiter: int | None = None) -> SolveResult:
    """Solve K u = f subject to the conditions.

    K : (N, N) sparse stiffness; f : (N,) load; bcs : :class:`Dirichlet`
    conditions on EFG facets; D : DOFs with prescribed values (FE nodes),
    integer indices or a boolean mask of shape (N,); x : (N,) array holding
    those values at D (zero by default; it needs D, its other entries are
    not read).
    method : "direct" (SuperLU) or "cg" (Jacobi-preconditioned conjugate
    gradients to relative residual ``tol``; symmetric positive definite
    systems only, so no Lagrange conditions; EFG stiffnesses are badly
    conditioned and converge slowly).
    Returns u (N,); for Lagrange conditions ``u.multipliers`` holds λ
    (the reaction tractions at the multiplier vertices). The direct solve
    raises ValueError naming the rigid-body motion D and bcs leave free
    (a singular system), also when the load does no work on it (DOFs 2i,
    2i + 1 are u_x, u_y of node i, as :meth:`Model.dofs` numbers them);
    CG does not check that.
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
    bcs = list(bcs)
    K0 = K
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
    layout = _Layout(K0, free, used, _constraints_in_words(int(fixed.sum()), bcs))
    sol = _solve_direct(Kff, G[:, free] if G.shape[0] else None, rhs[free], q, layout)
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


def _dof_indices(D, N: int) -> ndarray:
    """D as (k,) int64 DOF indices: integers, a boolean mask (N,), or
    floats with integral values (np.concatenate with an empty list makes
    them); ValueError for anything else (a float would be truncated)."""
    D = np.asarray(D)
    if D.dtype == bool:
        if D.shape != (N,):
            raise ValueError(f"solve: a boolean mask D must have shape ({N},), got {D.shape}")
        return np.nonzero(D)[0]
    D = D.ravel()
    if D.dtype.kind in "iu":
        return D.astype(np.int64)
    if D.dtype.kind == "f":
        bad = ~np.isfinite(D) | (D != np.round(D))
        if not bad.any():
            return D.astype(np.int64)
        raise ValueError(f"solve: D must hold integer DOF indices, got non-integer values "
                         f"{D[bad][:5].tolist()} at positions {np.nonzero(bad)[0][:5].tolist()} "
                         f"({int(bad.sum())} in all)")
    raise ValueError(f"solve: D must hold integer DOF indices or be a boolean mask of shape "
                     f"({N},), got {D.dtype} values")


def _prescribed(N: int, D: ndarray | None, x: ndarray | None) -> tuple[ndarray, ndarray]:
    """u (N,) holding the prescribed values x[D] (zero elsewhere) and the
    mask (N,) of the prescribed DOFs."""
    u = np.zeros(N)
    if x is not None:
        if D is None:
            raise ValueError("solve: x holds the values at the prescribed DOFs D and is not "
                             "read without D: give D too, or leave x out")
        x = np.asarray(x, dtype=float)
        if x.shape != (N,):
            raise ValueError(f"x must have shape ({N},), got {x.shape}")
    fixed = np.zeros(N, dtype=bool)
    if D is not None:
        D = _dof_indices(D, N)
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


SINGULAR = ("the linear system is singular or too ill-conditioned to solve: some rigid-body "
            "motion is not constrained (check the boundary conditions)")


def _solve_direct(Kff, Gf, b: ndarray, q: ndarray, layout: _Layout) -> ndarray:
    """SuperLU on the free DOFs, with the multiplier rows Gf (or None), of
    the scaled system Â = S⁻¹ A S⁻¹ (see :func:`_jacobi_scale`): the
    solution (then λ); ValueError naming a rigid-body motion the conditions
    leave free, or for a singular or ill-conditioned system (a residual
    above 1e-6 relative)."""
    A = (bmat([[Kff, Gf.T], [Gf, None]], format="csc") if Gf is not None
         else csr_matrix(Kff).tocsc())
    rhs = np.concatenate([b, q])
    if not rhs.size:  # every DOF prescribed
        return rhs
    s = _jacobi_scale(Kff, Gf)
    Ah = _scaled(A, s)
    lu = _factor(Ah)
    if lu is None or not _smallest_ratio(lu.solve, Ah) >= NEAR_SINGULAR:
        _refuse_free_motion(Ah, lu, s, Kff.shape[0], layout)
    if lu is None:
        raise ValueError(SINGULAR)
    sol = lu.solve(rhs / s) / s
    if not np.all(np.isfinite(sol)) or (np.linalg.norm(A @ sol - rhs)
                                        > 1e-6 * max(np.linalg.norm(rhs), 1e-300)):
        raise ValueError(SINGULAR)
    return sol


def _factor(A):
    """SuperLU factorization of A (n, n) CSC, or None if exactly singular."""
    try:
        return splu(A)
    except RuntimeError:  # "Factor is exactly singular"
        return None


def _jacobi_scale(Kff, Gf) -> ndarray:
    """s (n,) with Â = S⁻¹ A S⁻¹ of unit diagonal on the displacements and
    multiplier rows of unit norm (S = diag(s))."""
    d = _positive(np.abs(Kff.diagonal()))
    if Gf is None:
        return np.sqrt(d)
    Gs = csr_matrix(Gf) @ diags(1.0 / np.sqrt(d))
    dl = _positive(np.asarray(Gs.multiply(Gs).sum(axis=1)).ravel())
    return np.sqrt(np.concatenate([d, dl]))


def _positive(d: ndarray) -> ndarray:
    """d (n,) ≥ 0 with its zeros replaced by its largest entry (1 if all are
    zero): scale factors for rows and columns."""
    return np.where(d > 0, d, d.max() if d.size and d.max() > 0 else 1.0)


def _scaled(A, s: ndarray):
    """Â = S⁻¹ A S⁻¹ (CSC) for A (n, n) CSC and S = diag(s)."""
    col = np.repeat(np.arange(A.shape[1]), np.diff(A.indptr))
    Ah = A.copy()
    Ah.data = A.data / (s[A.indices] * s[col])
    return Ah


def _smallest_ratio(lu_solve, Ah, iterations: int = 1) -> float:
    """‖Â y‖ / ‖y‖ after ``iterations`` steps of inverse iteration y ← Â⁻¹ y
    from a fixed random vector: at least the smallest singular value of Â,
    near it when that is far below the others (round-off, 1e-16..1e-14, for
    a free motion); the cost is a pair of triangular solves per step."""
    y = np.random.default_rng(0).standard_normal(Ah.shape[0])
    for _ in range(iterations):
        y = lu_solve(y / np.linalg.norm(y))
    return float(np.linalg.norm(Ah @ y) / np.linalg.norm(y))


def _near_null(Ah, lu, k: int = 8) -> ndarray:
    """(n, m) orthonormal vectors spanning the near-null space of Â
    (‖Â y‖ < NEAR_SINGULAR ‖y‖): block inverse iteration (k vectors, 3
    steps) on lu, or on Â + 1e-8 I when Â is exactly singular (lu None)."""
    n = Ah.shape[0]
    if lu is None:
        lu = _factor((Ah + 1e-8 * identity(n)).tocsc())
        if lu is None:
            return np.zeros((n, 0))
    Y = np.random.default_rng(1).standard_normal((n, min(k, n)))
    for _ in range(3):
        Y = lu.solve(np.linalg.qr(Y)[0])
        if not np.all(np.isfinite(Y)):
            return np.zeros((n, 0))
    Q = np.linalg.qr(Y)[0]
    _, sv, Vt = np.linalg.svd(Ah @ Q, full_matrices=False)
    return Q @ Vt[sv < NEAR_SINGULAR].T


def _refuse_free_motion(Ah, lu, s: ndarray, n: int, layout: _Layout) -> None:
    """ValueError naming the rigid-body motions in the near-null space of Â
    (n displacements first, then multipliers); returns if there is none (an
    ill-conditioned but constrained system).

    The motions there (not multiplier modes) with no energy in K alone,
    ‖D₀^-½ K₀ w‖ < RIGID ‖D₀^½ w‖ (D₀ its diagonal), are rigid motions or
    coefficient patterns that large EFG supports smooth to a zero field;
    :func:`_rigid_parts` tells them apart.
    """
    X = _near_null(Ah, lu)[:n]
    P, sv, _ = np.linalg.svd(X, full_matrices=False)
    N = layout.K0.shape[0]
    W = np.zeros((N, int(np.sum(sv > 1e-3))))
    W[layout.free] = P[:, sv > 1e-3] / s[:n, None]  # physical motions
    if not W.shape[1]:
        return
    root = np.sqrt(_positive(np.abs(layout.K0.diagonal())))
    q, Z = _quotients(W, layout.K0, root)
    Z = Z[:, q < RIGID]
    head = "the linear system is singular as some rigid-body motion is not constrained: "
    if Z.shape[1] and N % 2:  # not two components per node: the motions have no names
        raise ValueError(f"{head}{layout.given} {Z.shape[1]} zero-energy motion(s) free")
    found = _rigid_parts(Z / np.linalg.norm(Z, axis=0), layout, root) if Z.shape[1] else []
    if found:
        raise ValueError(head + _free_motion_text(found, layout))


def _quotients(W: ndarray, K0, root: ndarray, energy: bool = False) -> tuple[ndarray, ndarray]:
    """The stationary values q (m,) of ‖D₀^-½ K₀ w‖ / ‖D₀^½ w‖ (or, with
    ``energy``, of wᵀK₀w / wᵀD₀w) over the span of W (N, m), root =
    √diag(K₀) (N,), and the vectors (N, m) giving them."""
    _, R = np.linalg.qr(root[:, None] * W)
    KW = K0 @ W
    if energy:
        H = np.linalg.solve(R.T, np.linalg.solve(R.T, W.T @ KW).T)  # R⁻ᵀ WᵀK₀W R⁻¹
        q, Z = np.linalg.eigh(0.5 * (H + H.T))
        return q, W @ np.linalg.solve(R, Z)
    M = np.linalg.solve(R.T, (KW / root[:, None]).T).T  # D₀^-½ K₀ W R⁻¹
    _, q, Zt = np.linalg.svd(M, full_matrices=False)
    return q, W @ np.linalg.solve(R, Zt.T)


def _rigid_parts(Z: ndarray, layout: _Layout, root: ndarray) -> list[tuple]:
    """(part, parts, DOFs, translation directions (t, 2), rotations) of each
    part of the body (connected in K₀) with a rigid motion in the span of
    the zero-energy motions Z (N, m). A translation is one if its pattern
    (1 on the x or y DOFs of the part) lies in the span; a rotation if a
    motion turned by 90° at every node (w_x, w_y → w_y, −w_x: a rotation
    becomes a uniform dilatation) has energy, (Jw)ᵀK₀(Jw) > ROTATION
    (Jw)ᵀD₀(Jw) (about 1/N for a rotation), which a zero field turned stays
    without (below 1e-13 measured)."""
    label = _parts(layout.K0, root)
    parts = np.unique(label[layout.used])
    found = []
    for i, part in enumerate(parts):
        S = np.nonzero((label == part) & layout.used)[0]
        Ub, sb, _ = np.linalg.svd(Z[S], full_matrices=False)
        if not np.any(sb > 1e-3):
            continue
        U = np.zeros((Z.shape[0], int(np.sum(sb > 1e-3))))
        U[S] = Ub[:, sb > 1e-3]
        T = np.zeros((Z.shape[0], 2))
        T[S[S % 2 == 0], 0] = 1.0
        T[S[S % 2 == 1], 1] = 1.0
        T /= np.maximum(np.linalg.norm(T, axis=0), 1e-300)
        _, st, vt = np.linalg.svd(U.T @ T, full_matrices=False)
        JU = np.empty_like(U)
        JU[0::2], JU[1::2] = U[1::2], -U[0::2]
        rotations = int(np.sum(_quotients(JU, layout.K0, root, energy=True)[0] > ROTATION))
        if np.any(st > 0.99) or rotations:
            found.append((i, parts.size, S, vt[st > 0.99], rotations))
    return found


def _constraints_in_words(nfixed: int, bcs: list) -> str:
    """'the constraints (D: 2 DOFs; bcs: 1 lagrange)' or 'no constraint ...'."""
    given = [f"D: {nfixed} DOF{'s' * (nfixed != 1)}"] if nfixed else []
    methods = [getattr(bc, "method", "?") for bc in bcs]
    if methods:
        given.append("bcs: " + ", ".join(f"{methods.count(m)} {m}" for m in dict.fromkeys(methods)))
    if not given:
        return "no constraint is given (D and bcs are empty), which leaves"
    return f"the constraints ({'; '.join(given)}) leave"


def _parts(K0, root: ndarray) -> ndarray:
    """(N,) label of the connected part of each DOF: K₀'s graph without its
    stored zeros and round-off couplings (|K_ij| ≤ 1e-12 √(K_ii K_jj))."""
    C = K0.tocoo()
    keep = np.abs(C.data) > 1e-12 * root[C.row] * root[C.col]
    graph = csr_matrix((np.ones(int(keep.sum())), (C.row[keep], C.col[keep])), shape=K0.shape)
    return connected_components(graph, directed=False)[1]


def _free_motion_text(found: list[tuple], layout: _Layout) -> str:
    """The free motions of :func:`_rigid_parts` in words, with a hint."""
    texts = []
    for i, nparts, S, moves, rotations in found:
        text = _motion_words(moves, rotations)
        if nparts > 1:
            text += (f" of part {i + 1} of {nparts} (the part holding DOFs "
                     f"{S[:6].tolist()}{', …' if S.size > 6 else ''}: a crack cuts it off or "
                     f"no cell joins it to the rest)")
        texts.append(text)
    return f"{layout.given} {'; '.join(texts)} free ({_hint(found)})"


def _motion_words(moves: ndarray, rotations: int) -> str:
    """'a translation in x', 'translations in x and y and a rigid-body
    rotation' ... from the translation directions moves (t, 2)."""
    words = []
    if len(moves) == 2:
        words.append("translations in x and y")
    elif len(moves) == 1:
        a, b = moves[0] * np.sign(moves[0][np.argmax(abs(moves[0]))])
        words.append("a translation in x" if abs(b) < 1e-3 else "a translation in y"
                     if abs(a) < 1e-3 else f"a translation along ({a:.3g}, {b:.3g})")
    if rotations > 0:
        words.append("a rigid-body rotation")
    return " and ".join(words)


def _hint(found: list[tuple]) -> str:
    """What to add for the free motions of :func:`_rigid_parts`."""
    moves = [len(f[3]) for f in found]
    rotations = [f[4] > 0 for f in found]
    if any(m == 2 and r for m, r in zip(moves, rotations)):
        return "nothing supports it: give D or a Dirichlet condition in bcs"
    if not any(moves):
        return "fix a second point, or a DOF that the rotation about the fixed point moves"
    if any(rotations):
        return "prescribe the free displacement at a point and fix a second point"
    return "prescribe the displacement in that direction at a point"

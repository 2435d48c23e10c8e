"""numba kernels of the assembly (:mod:`skfem_efg.assembly` holds the
Python side): the node graph of a CSR pattern, the row-owned stiffness and
mass kernels (each thread adds only the rows it owns, so there are no
races), the scatter of BLAS pair integrals into CSR data, and the kernels
of any first-order form (:mod:`skfem_efg.forms`).

The thread-owned kernels are compiled serial with ``nogil=True`` as parts
``(th, nthreads, ...)``; their public names run the parts at once through
:func:`skfem_efg.threads.run_parts` (``parallel=True`` would compile each
for seconds on a cold start).
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numpy import ndarray

from .mls.search import sort_inplace
from .threads import run_parts


@njit(cache=True, nogil=True)
def _graph_part(th, nthreads, nbr, cptr, cells, nvert, counts, ptr, idx, fill):
    """Rows th·chunk … of the node graph: their lengths into ``counts``
    (``fill`` False), or their sorted columns into idx[ptr[i]:ptr[i + 1]]."""
    chunk = (nvert + nthreads - 1) // nthreads
    mark = np.full(nvert, -1, dtype=np.int64)
    for i in range(th * chunk, min(nvert, (th + 1) * chunk)):
        o = ptr[i]
        for t in range(cptr[i], cptr[i + 1]):
            row = nbr[cells[t]]
            for j in row:
                if j < 0:
                    break
                if mark[j] != i:
                    mark[j] = i
                    if fill:
                        idx[o] = j
                    o += 1
        if fill:
            sort_inplace(idx[ptr[i]:ptr[i + 1]])
        else:
            counts[i] = o - ptr[i]


def node_graph(nbr: ndarray, cptr: ndarray, cells: ndarray, nvert: int,
               nthreads: int) -> tuple[ndarray, ndarray]:
    """Rows of the node graph (indptr (nvert + 1,), indices) from the cells'
    nodes nbr (ng, nmax, −1 padded) and node → cell lists (cptr, cells),
    cut into ``nthreads`` parts."""
    counts = np.zeros(nvert, dtype=np.int64)
    ptr = np.zeros(nvert + 1, dtype=np.int64)
    run_parts(nthreads, _graph_part, nbr, cptr, cells, nvert, counts, ptr, ptr, False)
    np.cumsum(counts, out=ptr[1:])
    idx = np.empty(ptr[nvert], dtype=np.int64)
    run_parts(nthreads, _graph_part, nbr, cptr, cells, nvert, counts, ptr, idx, True)
    return ptr, idx


@njit(cache=True)
def fill_dof_cols(nptr, cols, out):
    nn = nptr.size - 1
    for i in range(nn):
        a0 = nptr[i]
        L = nptr[i + 1] - a0
        base = 4 * a0
        for a in range(2):
            for t in range(2 * L):
                out[base + 2 * a * L + t] = cols[2 * a0 + t]


@njit(cache=True)
def pairs_in_graph(nbr, nptr, nidx, nvert):
    mark = np.full(nvert, -1, dtype=np.int64)
    for g in range(nbr.shape[0]):
        for a in range(nbr.shape[1]):
            i = nbr[g, a]
            if i < 0:
                break
            for s in range(nptr[i], nptr[i + 1]):
                mark[nidx[s]] = g * nvert + i
            for b in range(nbr.shape[1]):
                j = nbr[g, b]
                if j < 0:
                    break
                if mark[j] != g * nvert + i:
                    return False
    return True


@njit(cache=True)
def owns_a_row(nbr, c, n, th, nthreads):
    """True if thread th owns one of cell c's node rows (I % nthreads)."""
    for i in range(n):
        if nbr[c, i] % nthreads == th:
            return True
    return False


@njit(cache=True)
def mark_row(mypos, nptr, nidx, I):
    """mypos[J] = position of J in node row I; returns (row start, length)."""
    r0 = nptr[I]
    L = nptr[I + 1] - r0
    for s in range(r0, r0 + L):
        mypos[nidx[s]] = s - r0
    return r0, L


@njit(cache=True, nogil=True, fastmath={"reassoc", "contract"})
def _stiffness_part(th, nthreads, dphi, dx, nbr, nnb, D, nptr, nidx, nvert, data):
    """Add ∫ B_Iᵀ D B_J dΩ of every cell into CSR ``data``.

    Thread th owns the node rows I with I % nthreads == th and computes, for
    each cell, the full rows i of the node-pair integrals
    G_ab[i, j] = Σ_q φ_i,a φ_j,b dx_q (vectorised over j), then adds the
    2×2 blocks D-weighted into its own rows: no races, no scratch per cell
    beyond (nq, nmax) arrays."""
    ng = nbr.shape[0]
    nmax = nbr.shape[1]
    nq = dx.shape[1]
    mypos = np.zeros(nvert, dtype=np.int64)
    BX = np.empty((nq, nmax))
    BY = np.empty((nq, nmax))
    WX = np.empty((nq, nmax))
    WY = np.empty((nq, nmax))
    gxx = np.empty(nmax)
    gxy = np.empty(nmax)
    gyx = np.empty(nmax)
    gyy = np.empty(nmax)
    for c in range(ng):
        n = nnb[c]
        if not owns_a_row(nbr, c, n, th, nthreads):
            continue
        for q in range(nq):
            w = dx[c, q]
            for j in range(n):
                bx = dphi[0, c, j, q]
                by = dphi[1, c, j, q]
                BX[q, j] = bx
                BY[q, j] = by
                WX[q, j] = bx * w
                WY[q, j] = by * w
        d = D[c]
        for i in range(n):
            I = nbr[c, i]
            if I % nthreads != th:
                continue
            for j in range(n):
                gxx[j] = 0.0
                gxy[j] = 0.0
                gyx[j] = 0.0
                gyy[j] = 0.0
            for q in range(nq):
                ax = WX[q, i]
                ay = WY[q, i]
                for j in range(n):
                    gxx[j] += ax * BX[q, j]
                    gxy[j] += ax * BY[q, j]
                    gyx[j] += ay * BX[q, j]
                    gyy[j] += ay * BY[q, j]
            r0, L = mark_row(mypos, nptr, nidx, I)
            base = 4 * r0
            for j in range(n):
                k = mypos[nbr[c, j]]
                o0 = base + 2 * k
                o1 = base + 2 * L + 2 * k
                data[o0] += (d[0, 0] * gxx[j] + d[0, 2] * gxy[j] + d[2, 0] * gyx[j]
                             + d[2, 2] * gyy[j])
                data[o0 + 1] += (d[0, 1] * gxy[j] + d[0, 2] * gxx[j] + d[2, 1] * gyy[j]
                                 + d[2, 2] * gyx[j])
                data[o1] += (d[1, 0] * gyx[j] + d[1, 2] * gyy[j] + d[2, 0] * gxx[j]
                             + d[2, 2] * gxy[j])
                data[o1 + 1] += (d[1, 1] * gyy[j] + d[1, 2] * gyx[j] + d[2, 1] * gxy[j]
                                 + d[2, 2] * gxx[j])


@njit(cache=True)
def _scatter_sorted(G, H, use_h, D, nbr, nnb, c0, nptr, nidx, data, mypos, node, cell, place):
    """The loop of :func:`scatter_pairs` over the (node, cell r, slot i)
    triples in node order."""
    nmax = nbr.shape[1]
    kxx = np.empty(nmax)
    kxy = np.empty(nmax)
    kyx = np.empty(nmax)
    kyy = np.empty(nmax)
    prev = -1
    base = 0
    L = 0
    for t in range(node.size):
        if node[t] != prev:
            prev = node[t]
            r0, L = mark_row(mypos, nptr, nidx, prev)
            base = 4 * r0
        r = cell[t]
        i = place[t]
        c = c0 + r
        n = nnb[c]
        d = D[c]
        for j in range(n):  # the blocks of row i, then into the CSR row
            gxx = G[r, 2 * i, 2 * j]
            gxy = G[r, 2 * i, 2 * j + 1]
            gyx = G[r, 2 * i + 1, 2 * j]
            gyy = G[r, 2 * i + 1, 2 * j + 1]
            if use_h:
                gxx -= H[r, 2 * i, 2 * j]
                gxy -= H[r, 2 * i, 2 * j + 1]
                gyx -= H[r, 2 * i + 1, 2 * j]
                gyy -= H[r, 2 * i + 1, 2 * j + 1]
            kxx[j] = d[0, 0] * gxx + d[0, 2] * gxy + d[2, 0] * gyx + d[2, 2] * gyy
            kxy[j] = d[0, 1] * gxy + d[0, 2] * gxx + d[2, 1] * gyy + d[2, 2] * gyx
            kyx[j] = d[1, 0] * gyx + d[1, 2] * gyy + d[2, 0] * gxx + d[2, 2] * gxy
            kyy[j] = d[1, 1] * gyy + d[1, 2] * gyx + d[2, 1] * gxy + d[2, 2] * gxx
        for j in range(n):
            k = mypos[nbr[c, j]]
            o0 = base + 2 * k
            o1 = base + 2 * L + 2 * k
            data[o0] += kxx[j]
            data[o0 + 1] += kxy[j]
            data[o1] += kyx[j]
            data[o1 + 1] += kyy[j]


def scatter_pairs(G: ndarray, H: ndarray, use_h: bool, D: ndarray, nbr: ndarray,
                  nnb: ndarray, c0: int, nptr: ndarray, nidx: ndarray, data: ndarray,
                  mypos: ndarray) -> None:
    """data += the D-weighted blocks of G − H (H only if ``use_h``; G, H
    (ng, 2·nmax, 2·nmax)) of cells c0 … c0 + ng − 1 (rows of nbr, nnb, D
    (…, 3, 3)) into CSR ``data``; mypos (nvert,) int64 scratch. The cells'
    node rows are visited in node order (a stable NumPy sort), so a row
    shared by several cells is located once."""
    ng = G.shape[0]
    counts = nnb[c0:c0 + ng]
    cell, place = np.nonzero(np.arange(nbr.shape[1])[None, :] < counts[:, None])
    node = nbr[c0:c0 + ng][cell, place]
    order = np.argsort(node, kind="stable")
    _scatter_sorted(G, H, use_h, D, nbr, nnb, c0, nptr, nidx, data, mypos, node[order],
                    cell[order], place[order])


@njit(cache=True, nogil=True, fastmath={"reassoc", "contract"})
def _mass_part(th, nthreads, phi, dxr, nbr, nnb, nptr, nidx, nvert, data):
    """Add ∫ρ φ_I φ_J dΩ into both diagonal component blocks of CSR ``data``
    (``dxr`` = ρ·dx per point); rows owned per thread as in the stiffness."""
    ng = nbr.shape[0]
    nmax = nbr.shape[1]
    nq = dxr.shape[1]
    mypos = np.zeros(nvert, dtype=np.int64)
    B = np.empty((nq, nmax))
    g = np.empty(nmax)
    for c in range(ng):
        n = nnb[c]
        if not owns_a_row(nbr, c, n, th, nthreads):
            continue
        for q in range(nq):
            for j in range(n):
                B[q, j] = phi[c, j, q]
        for i in range(n):
            I = nbr[c, i]
            if I % nthreads != th:
                continue
            for j in range(n):
                g[j] = 0.0
            for q in range(nq):
                a = B[q, i] * dxr[c, q]
                for j in range(n):
                    g[j] += a * B[q, j]
            r0, L = mark_row(mypos, nptr, nidx, I)
            base = 4 * r0
            for j in range(n):
                k = mypos[nbr[c, j]]
                data[base + 2 * k] += g[j]
                data[base + 2 * L + 2 * k + 1] += g[j]


@njit(cache=True)
def _load_parts(B, W, phi, dphi, dx, c, n, used, weighted):
    """B[p, q, j] = part p (0 φ, 1 ∂φ/∂x, 2 ∂φ/∂y) of node j of cell c at
    point q, for the parts marked ``used``; W = B·dx where ``weighted``."""
    for q in range(dx.shape[1]):
        w = dx[c, q]
        for p in range(3):
            if not used[p]:
                continue
            for j in range(n):
                b = phi[c, j, q] if p == 0 else dphi[p - 1, c, j, q]
                B[p, q, j] = b
                if weighted:
                    W[p, q, j] = b * w


@njit(cache=True)
def _add_row_blocks(data, rb, live, nbr, c, n, nc, r0, L, mypos):
    """data += rb[f, e, j] at (row nc·I + f, column nc·nbr[c, j] + e) of
    node row I (start r0, length L, positions marked in mypos), for the
    component blocks that are ``live``."""
    for f in range(nc):
        base = nc * nc * r0 + f * nc * L
        for e in range(nc):
            if live[f, e]:
                for j in range(n):
                    data[base + nc * mypos[nbr[c, j]] + e] += rb[f, e, j]


@njit(cache=True, nogil=True, fastmath={"reassoc", "contract"})
def _constant_form_part(th, nthreads, phi, dphi, dx, C, s_act, t_act, nbr, nnb, nc, nptr, nidx,
                        nvert, data):
    """Add a form with coefficients constant in each group into CSR ``data``
    (entry (nc·I + a, nc·J + b) at nc²·nptr[I] + a·nc·L + nc·k + b, L the
    length of node row I and k the position of J in it: the DOF pattern of
    :func:`~skfem_efg.assembly.dof_pattern` for nc = 2, the node pattern
    for nc = 1). Entry (test node i, component f; trial node j, component
    e) is Σ_st C[g, e, s, f, t] ∫ S_s(j) S_t(i), S_0 = φ, S_1 = ∂φ/∂x,
    S_2 = ∂φ/∂y, over the parts the form reads (s in s_act, t in t_act).
    Rows owned per thread as in :func:`stiffness_kernel`: the same work per
    node pair for elasticity."""
    ng = nbr.shape[0]
    nmax = nbr.shape[1]
    nq = dx.shape[1]
    ns = s_act.size
    nt = t_act.size
    used = np.zeros(3, dtype=np.bool_)
    used[s_act] = True
    used[t_act] = True
    mypos = np.zeros(nvert, dtype=np.int64)
    B = np.zeros((3, nq, nmax))
    W = np.zeros((3, nq, nmax))
    g = np.empty((nt * ns, nmax))
    cc = np.empty((nc, nc, nt * ns))
    rb = np.empty((nc, nc, nmax))
    live = np.zeros((nc, nc), dtype=np.bool_)
    for c in range(ng):
        n = nnb[c]
        if not owns_a_row(nbr, c, n, th, nthreads):
            continue
        _load_parts(B, W, phi, dphi, dx, c, n, used, True)
        for f in range(nc):
            for e in range(nc):
                live[f, e] = False
                for tb in range(nt):
                    for sa in range(ns):
                        cf = C[c, e, s_act[sa], f, t_act[tb]]
                        cc[f, e, tb * ns + sa] = cf
                        if cf != 0.0:
                            live[f, e] = True
        for i in range(n):
            I = nbr[c, i]
            if I % nthreads != th:
                continue
            for k in range(nt * ns):
                for j in range(n):
                    g[k, j] = 0.0
            for q in range(nq):
                for tb in range(nt):
                    a = W[t_act[tb], q, i]
                    for sa in range(ns):
                        k = tb * ns + sa
                        s = s_act[sa]
                        for j in range(n):
                            g[k, j] += a * B[s, q, j]
            for f in range(nc):
                for e in range(nc):
                    for j in range(n):
                        rb[f, e, j] = 0.0
                    for k in range(nt * ns):
                        cf = cc[f, e, k]
                        if cf != 0.0:
                            for j in range(n):
                                rb[f, e, j] += cf * g[k, j]
            r0, L = mark_row(mypos, nptr, nidx, I)
            _add_row_blocks(data, rb, live, nbr, c, n, nc, r0, L, mypos)


@njit(cache=True, nogil=True, fastmath={"reassoc", "contract"})
def _variable_form_part(th, nthreads, phi, dphi, Cdx, s_act, t_act, nbr, nnb, nc, nptr, nidx,
                        nvert, data):
    """As :func:`constant_form_kernel` for coefficients that vary from
    point to point: Cdx (ng, nq, nc, 3, nc, 3) holds C[e, s, f, t]·dx at
    each point; entry (i, f; j, e) is Σ_q Σ_st Cdx[g, q, e, s, f, t]
    S_s(j) S_t(i). Per row i and point q the test side is folded in first
    (nc²·len(s_act) numbers), then one pass over the trial nodes j."""
    ng = nbr.shape[0]
    nmax = nbr.shape[1]
    nq = Cdx.shape[1]
    dxq = np.ones((ng, nq))  # the weights are in Cdx; _load_parts only reads nq from it
    ns = s_act.size
    nt = t_act.size
    used = np.zeros(3, dtype=np.bool_)
    used[s_act] = True
    used[t_act] = True
    mypos = np.zeros(nvert, dtype=np.int64)
    B = np.zeros((3, nq, nmax))
    a = np.empty((nq, nc, nc, ns))
    rb = np.empty((nc, nc, nmax))
    live = np.zeros((nc, nc), dtype=np.bool_)
    for c in range(ng):
        n = nnb[c]
        if not owns_a_row(nbr, c, n, th, nthreads):
            continue
        _load_parts(B, B, phi, dphi, dxq, c, n, used, False)
        for f in range(nc):
            for e in range(nc):
                live[f, e] = False
                for q in range(nq):
                    for sa in range(ns):
                        for tb in range(nt):
                            if Cdx[c, q, e, s_act[sa], f, t_act[tb]] != 0.0:
                                live[f, e] = True
        for i in range(n):
            I = nbr[c, i]
            if I % nthreads != th:
                continue
            for q in range(nq):
                for f in range(nc):
                    for e in range(nc):
                        for sa in range(ns):
                            acc = 0.0
                            for tb in range(nt):
                                t = t_act[tb]
                                acc += Cdx[c, q, e, s_act[sa], f, t] * B[t, q, i]
                            a[q, f, e, sa] = acc
            for f in range(nc):
                for e in range(nc):
                    for j in range(n):
                        rb[f, e, j] = 0.0
                    if not live[f, e]:
                        continue
                    for q in range(nq):
                        for sa in range(ns):
                            cf = a[q, f, e, sa]
                            if cf != 0.0:
                                s = s_act[sa]
                                for j in range(n):
                                    rb[f, e, j] += cf * B[s, q, j]
            r0, L = mark_row(mypos, nptr, nidx, I)
            _add_row_blocks(data, rb, live, nbr, c, n, nc, r0, L, mypos)


def stiffness_kernel(dphi: ndarray, dx: ndarray, nbr: ndarray, nnb: ndarray, D: ndarray,
                     nptr: ndarray, nidx: ndarray, nvert: int, nthreads: int,
                     data: ndarray) -> None:
    """Add ∫ B_Iᵀ D B_J dΩ into CSR ``data``: dphi (2, ng, nmax, nq), dx
    (ng, nq), D (ng, 3, 3), node pattern (nptr, nidx); :func:`_stiffness_part`
    on ``nthreads`` threads."""
    run_parts(nthreads, _stiffness_part, dphi, dx, nbr, nnb, D, nptr, nidx, nvert, data)


def mass_kernel(phi: ndarray, dxr: ndarray, nbr: ndarray, nnb: ndarray, nptr: ndarray,
                nidx: ndarray, nvert: int, nthreads: int, data: ndarray) -> None:
    """Add ∫ρ φ_I φ_J dΩ into CSR ``data``: phi (ng, nmax, nq), dxr = ρ·dx
    (ng, nq); :func:`_mass_part` on ``nthreads`` threads."""
    run_parts(nthreads, _mass_part, phi, dxr, nbr, nnb, nptr, nidx, nvert, data)


def constant_form_kernel(phi: ndarray, dphi: ndarray, dx: ndarray, C: ndarray, s_act: ndarray,
                         t_act: ndarray, nbr: ndarray, nnb: ndarray, nc: int, nptr: ndarray,
                         nidx: ndarray, nvert: int, nthreads: int, data: ndarray) -> None:
    """Add a form with coefficients C (ng, nc, 3, nc, 3) constant per group
    into CSR ``data``; :func:`_constant_form_part` on ``nthreads`` threads."""
    run_parts(nthreads, _constant_form_part, phi, dphi, dx, C, s_act, t_act, nbr, nnb, nc, nptr,
              nidx, nvert, data)


def variable_form_kernel(phi: ndarray, dphi: ndarray, Cdx: ndarray, s_act: ndarray,
                         t_act: ndarray, nbr: ndarray, nnb: ndarray, nc: int, nptr: ndarray,
                         nidx: ndarray, nvert: int, nthreads: int, data: ndarray) -> None:
    """Add a form with coefficients Cdx (ng, nq, nc, 3, nc, 3) varying per
    point into CSR ``data``; :func:`_variable_form_part` on ``nthreads``
    threads."""
    run_parts(nthreads, _variable_form_part, phi, dphi, Cdx, s_act, t_act, nbr, nnb, nc, nptr,
              nidx, nvert, data)

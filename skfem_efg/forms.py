"""scikit-fem's ``asm``, fast on EFG, interface and EFG facet bases for any
first-order form.

scikit-fem's ``BilinearForm`` calls the form once per pair of local DOFs:
6400 calls on an EFG cell with 40 nodes. A first-order bilinear form is
bilinear in (u, ∇u) and (v, ∇v), so at each quadrature point

    a(u, v) = Σ_ab C_ab(x) U_a V_b,

U_a the components of u and ∇u (3 for a scalar field, 6 for a 2D vector
field). Calling the form once per pair (a, b) with unit fields gives C at
the quadrature points (36 calls for two vector fields; at one point per
cell first, which is all a form with cell-wise constant coefficients
needs), one call with random fields checks that the form really is of
that kind, and a numba kernel adds the pair integrals of the function
parts the form reads, contracted with C, into the basis's CSR rows (the
hand-written stiffness kernel's work for elasticity). A mixed form (two
bases) gets batched BLAS local matrices. Linear forms go the same way with
one field; functionals have no basis loop and go to scikit-fem.

scikit-fem's loop is used (with a warning naming why) when a form is not
of this kind (it reads ``u.hess``, is nonlinear in u or v, is complex), or
a basis is neither compact nor a scalar or 2D vector scikit-fem basis.
"""

from __future__ import annotations

import warnings
from itertools import product
from typing import Any

import numpy as np
from numba import get_num_threads
from numpy import ndarray
from scipy.sparse import coo_matrix, csr_matrix
from skfem.assembly.form import BilinearForm, Form, Functional, LinearForm, TrilinearForm
from skfem.assembly.form.coo_data import COOData
from skfem.assembly.form.form import FormExtraParams
from skfem.element import DiscreteField, ElementVector

from .assembly import csr_pattern
from .kernels import constant_form_kernel, variable_form_kernel

#: entries of the local matrices held at once (about 16 MB)
_CHUNK_ENTRIES = 1 << 21


class NotFirstOrder(Exception):
    """The form or a basis is not what the fast path handles (the reason)."""


# -- the bases as scalar function sets ---------------------------------------

def _is_compact(basis) -> bool:
    return hasattr(basis, "mls") and hasattr(basis, "nbr")


def scalar_functions(basis) -> tuple[ndarray, int]:
    """(S, nc): the basis's functions as nc components of scalar functions,
    S (ng, nf, 3, nq) = (value, ∂x, ∂y) of function k, local DOF nc·k + c
    its component c (the layout of the compact bases and of scikit-fem's
    ``ElementVector``)."""
    if _is_compact(basis):
        m = basis.mls
        nc = getattr(basis, "ncomp", 2)
        return np.concatenate([m.phi[:, :, None], m.dphi.transpose(1, 2, 0, 3)], axis=2), nc
    fields = basis.basis
    if any(len(f) != 1 for f in fields[:1]):
        raise NotFirstOrder(f"{type(basis.elem).__name__} is a composite element")
    value = np.asarray(fields[0][0])
    if value.ndim == 2:  # scalar element
        nc, picks = 1, range(basis.Nbfun)
    elif isinstance(basis.elem, ElementVector) and value.shape[0] == 2 == basis.elem.dim:
        nc, picks = 2, range(0, basis.Nbfun, 2)  # component 0 of functions 2k
    else:
        raise NotFirstOrder(f"{type(basis.elem).__name__} is neither scalar nor a 2D "
                            f"ElementVector")
    S = np.empty((basis.nelems, len(picks), 3, value.shape[-1]))
    for k, j in enumerate(picks):
        f = fields[j][0]
        v, g = (np.asarray(f), f.grad) if nc == 1 else (np.asarray(f)[0], f.grad[0])
        if g is None or g.shape[0] != 2:
            raise NotFirstOrder(f"{type(basis.elem).__name__} has no 2D gradient")
        S[:, k, 0], S[:, k, 1], S[:, k, 2] = v, g[0], g[1]
    return S, nc


def _field(nc: int, ng: int, nq: int, comps: ndarray) -> DiscreteField:
    """A field whose component a (value c: 3c; ∂_d of c: 3c + 1 + d) is
    comps[a] (na, ng, nq)."""
    c = comps.reshape(nc, 3, ng, nq)
    if nc == 1:
        return DiscreteField(c[0, 0], c[0, 1:])
    return DiscreteField(c[:, 0], c[:, 1:])


def _unit_fields(nc: int, ng: int, nq: int) -> list[DiscreteField]:
    out = []
    for a in range(3 * nc):
        comps = np.zeros((3 * nc, ng, nq))
        comps[a] = 1.0
        out.append(_field(nc, ng, nq, comps))
    return out


def _call(form: Form, fields: tuple, w: FormExtraParams, shape: tuple) -> ndarray:
    try:
        value = form.form(*fields, w)
    except Exception as err:  # a form that needs more than values and gradients
        raise NotFirstOrder(f"the form fails on value-and-gradient fields ({type(err).__name__}: "
                            f"{err})") from err
    value = np.asarray(value)
    if np.iscomplexobj(value):
        raise NotFirstOrder("the form is complex")
    try:
        return np.broadcast_to(value, shape).astype(float)
    except ValueError as err:
        raise NotFirstOrder(f"the form returns shape {value.shape}, not {shape}") from err


def _check_multilinear(form, ncs, coeffs, w, shape) -> None:
    """One call with random fields against Σ C U V (or Σ c V); coeffs may
    be constant along the points (…, ng, 1)."""
    rng = np.random.default_rng(7)
    comps = [rng.uniform(-1.0, 1.0, (3 * nc,) + shape) for nc in ncs]
    got = _call(form, tuple(_field(nc, *shape, c) for nc, c in zip(ncs, comps)), w, shape)
    coeffs = np.broadcast_to(coeffs, coeffs.shape[:-1] + shape[-1:])
    if len(ncs) == 2:
        want = np.einsum("abgq,agq,bgq->gq", coeffs, comps[0], comps[1])
        scale = np.einsum("abgq,agq,bgq->gq", np.abs(coeffs), np.abs(comps[0]),
                          np.abs(comps[1]))
    else:
        want = np.einsum("agq,agq->gq", coeffs, comps[0])
        scale = np.einsum("agq,agq->gq", np.abs(coeffs), np.abs(comps[0]))
    err = np.abs(got - want).max()
    if not err <= 1e-11 * (scale.max() + 1e-300):
        kind = "bilinear" if len(ncs) == 2 else "linear"
        raise NotFirstOrder(f"the form is not {kind} in the values and gradients "
                            f"(off by {err:.3g})")


def form_parameters(basis, kwargs: dict) -> FormExtraParams:
    """``w`` as scikit-fem builds it: the basis's default parameters and the
    keyword fields (a DOF vector is interpolated at the points, an array of
    the points' shape becomes a field, numbers and tuples pass)."""
    w = dict(basis.default_parameters())
    nq = basis.X.shape[-1]
    for k, v in kwargs.items():
        if isinstance(v, DiscreteField):
            if v.shape[-1] != nq:
                raise ValueError(f"quadrature mismatch: {k!r} has {v.shape[-1]} points per "
                                 f"group, the basis {nq}")
        elif isinstance(v, ndarray) and v.ndim == 1:
            v = basis.interpolate(v)
        elif isinstance(v, ndarray):
            v = DiscreteField(v)
        w[k] = v
    return FormExtraParams(w)


def _first_points(w: FormExtraParams) -> FormExtraParams:
    """w at the first point of each group (every field sliced to […, :1])."""
    out = {}
    for k, v in w.items():
        if isinstance(v, DiscreteField):
            v = DiscreteField(*(None if c is None else c[..., :1] for c in v.astuple))
        out[k] = v
    return FormExtraParams(out)


def _probe(form, ncs, w, shape) -> ndarray:
    units = [_unit_fields(nc, *shape) for nc in ncs]
    if len(ncs) == 2:
        return np.array([[_call(form, (ua, vb), w, shape) for vb in units[1]]
                         for ua in units[0]])
    return np.array([_call(form, (vb,), w, shape) for vb in units[0]])


def coefficients(form: Form, ncs: tuple[int, ...], w: FormExtraParams,
                 shape: tuple[int, int]) -> tuple[ndarray, bool]:
    """The coefficients of a bilinear form, C (na, nb, ng, nq), or of a
    linear one, c (nb, ng, nq), at the quadrature points (ng, nq), and
    whether they are the same at every point of each group (then the last
    axis has length 1). One call per component (pair) with unit fields at
    the first point of each group, checked at all points with one call on
    random fields; where that fails, the same at all points. Raises
    :class:`NotFirstOrder` when the form is not bilinear (linear) in the
    components of its fields' values and gradients."""
    first = _probe(form, ncs, _first_points(w), (shape[0], 1))
    try:
        _check_multilinear(form, ncs, first, w, shape)
        return first, True
    except NotFirstOrder:
        pass
    C = _probe(form, ncs, w, shape)
    _check_multilinear(form, ncs, C, w, shape)
    return C, False


# -- local matrices and their assembly ---------------------------------------

def _local_matrices(Cdx: ndarray, Su: ndarray, ncu: int, Sv: ndarray, ncv: int) -> ndarray:
    """A (G, ncv·nl, ncu·nk): A[g, ncv·l + f, ncu·k + e] = Σ_q Σ_st
    Cdx[3e + s, 3f + t, g, q] Su[g, k, s, q] Sv[g, l, t, q]."""
    G, nk, _, nq = Su.shape
    nl = Sv.shape[1]
    A = np.zeros((G, nl, ncv, nk, ncu))
    for e, f in product(range(ncu), range(ncv)):
        block = Cdx[3 * e:3 * e + 3, 3 * f:3 * f + 3]
        ts = [t for t in range(3) if block[:, t].any()]
        if not ts:
            continue
        W = np.zeros((G, len(ts), nk, nq))
        for i, t in enumerate(ts):
            for s in range(3):
                if block[s, t].any():
                    W[:, i] += block[s, t][:, None, :] * Su[:, :, s, :]
        left = Sv[:, :, ts, :].reshape(G, nl, len(ts) * nq)
        A[:, :, f, :, e] = left @ W.transpose(0, 1, 3, 2).reshape(G, len(ts) * nq, nk)
    return A.reshape(G, nl * ncv, nk * ncu)


def _patterns(basis, nc: int) -> tuple[ndarray, ndarray, ndarray, ndarray]:
    """(node indptr, node indices, CSR indptr, CSR indices) of a compact
    basis's nc-DOF pattern."""
    nptr, nidx, dptr, dcols = csr_pattern(basis)
    return (nptr, nidx, dptr, dcols) if nc == 2 else (nptr, nidx, nptr, nidx)


def _same_quadrature(ub, vb) -> None:
    if ub.nelems != vb.nelems or ub.X.shape[-1] != vb.X.shape[-1]:
        raise ValueError(f"quadrature mismatch: the trial basis has {ub.nelems} groups of "
                         f"{ub.X.shape[-1]} points, the test basis {vb.nelems} of "
                         f"{vb.X.shape[-1]}")
    xu, xv = (np.asarray(b.global_coordinates()) for b in (ub, vb))
    scale = np.abs(xu).max() + 1e-300
    if not (np.allclose(xu, xv, rtol=0, atol=1e-12 * scale)
            and np.allclose(ub.dx, vb.dx, rtol=1e-12, atol=1e-14 * np.abs(ub.dx).max())):
        g = int(np.nonzero((np.abs(xu - xv) > 1e-12 * scale).any(axis=(0, 2))
                           | (np.abs(ub.dx - vb.dx) > 1e-12 * np.abs(ub.dx).max()).any(axis=1)
                           )[0][0])
        raise ValueError(f"the two bases integrate at different points or weights (group {g}, "
                         f"cell {ub.tind[g] if getattr(ub, 'tind', None) is not None else g}): "
                         f"build the other basis on this one's rule (e.g. "
                         f"efg.with_element(ElementQuad1()))")


def _active(mag: ndarray) -> tuple[ndarray, ndarray]:
    """The parts (0 value, 1 ∂x, 2 ∂y) of the trial and of the test
    functions a form reads, from |C| (nc, 3, nc, 3)."""
    return (np.nonzero(mag.max(axis=(0, 2, 3)) > 0)[0].astype(np.int64),
            np.nonzero(mag.max(axis=(0, 1, 2)) > 0)[0].astype(np.int64))


def _add_constant(data: ndarray, C: ndarray, basis, nc: int, nptr: ndarray,
                  nidx: ndarray) -> None:
    """data += the matrix of a form with coefficients C (3nc, 3nc, ng, 1)
    constant in each group, by one numba kernel over the parts of the
    functions the form reads (values, gradients): the hand-written
    stiffness kernel's work for elasticity."""
    Cg = np.ascontiguousarray(C[..., 0].reshape(nc, 3, nc, 3, -1).transpose(4, 0, 1, 2, 3))
    s_act, t_act = _active(np.abs(Cg).max(axis=0))
    if not s_act.size or not t_act.size:
        return
    m = basis.mls
    constant_form_kernel(np.ascontiguousarray(m.phi), np.ascontiguousarray(m.dphi),
                         np.ascontiguousarray(basis.dx), Cg, s_act, t_act,
                         np.ascontiguousarray(basis.nbr, dtype=np.int64),
                         np.ascontiguousarray(basis.nnb, dtype=np.int64), nc, nptr, nidx,
                         basis.mesh.nvertices, get_num_threads(), data)


def _add_variable(data: ndarray, Cdx: ndarray, basis, nc: int, nptr: ndarray,
                  nidx: ndarray) -> None:
    """data += the matrix of a form with coefficients·weights Cdx (3nc, 3nc,
    ng, nq) that vary from point to point (one numba kernel)."""
    Cq = np.ascontiguousarray(Cdx.reshape(nc, 3, nc, 3, *Cdx.shape[2:]).transpose(4, 5, 0, 1,
                                                                                  2, 3))
    s_act, t_act = _active(np.abs(Cq).max(axis=(0, 1)))
    if not s_act.size or not t_act.size:
        return
    m = basis.mls
    variable_form_kernel(np.ascontiguousarray(m.phi), np.ascontiguousarray(m.dphi), Cq,
                         s_act, t_act, np.ascontiguousarray(basis.nbr, dtype=np.int64),
                         np.ascontiguousarray(basis.nnb, dtype=np.int64), nc, nptr, nidx,
                         basis.mesh.nvertices, get_num_threads(), data)


def _bilinear(form: BilinearForm, ub, vb, kwargs: dict) -> csr_matrix:
    if vb is None:
        vb = ub
    elif vb is not ub:
        _same_quadrature(ub, vb)
    same = vb is ub and _is_compact(ub)
    if same:
        ncu = ncv = getattr(ub, "ncomp", 2)
    else:
        Su, ncu = scalar_functions(ub)
        Sv, ncv = scalar_functions(vb)
    w = form_parameters(ub, kwargs)
    C, constant = coefficients(form, (ncu, ncv), w, ub.dx.shape)
    if same:
        nptr, nidx, indptr, indices = _patterns(ub, ncu)
        data = np.zeros(indices.size)
        if constant:
            _add_constant(data, C, ub, ncu, nptr, nidx)
        else:
            _add_variable(data, C * ub.dx, ub, ncu, nptr, nidx)
        return csr_matrix((data, indices, indptr), shape=(vb.N, ub.N))
    Cdx = C * ub.dx
    ng = ub.nelems
    step = max(1, _CHUNK_ENTRIES // max(Su.shape[1] * ncu * Sv.shape[1] * ncv, 1))
    rows, cols, vals = [], [], []
    for c0 in range(0, ng, step):
        c = slice(c0, min(ng, c0 + step))
        A = _local_matrices(Cdx[:, :, c], Su[c], ncu, Sv[c], ncv)
        rows.append(np.broadcast_to(vb.element_dofs[:, c].T[:, :, None], A.shape).ravel())
        cols.append(np.broadcast_to(ub.element_dofs[:, c].T[:, None, :], A.shape).ravel())
        vals.append(A.ravel())
    K = coo_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                   shape=(vb.N, ub.N))
    K.eliminate_zeros()
    return K.tocsr()


def _linear(form: LinearForm, vb, kwargs: dict) -> ndarray:
    Sv, ncv = scalar_functions(vb)
    w = form_parameters(vb, kwargs)
    cdx = coefficients(form, (ncv,), w, vb.dx.shape)[0] * vb.dx  # (3 ncv, ng, nq)
    local = np.einsum("ftgq,gltq->glf", cdx.reshape(ncv, 3, *vb.dx.shape), Sv)
    return np.bincount(vb.element_dofs.T.ravel(), weights=local.reshape(vb.nelems, -1).ravel(),
                       minlength=vb.N)


def assemble(form: Form, *bases, fast: bool | None = None, **kwargs) -> Any:
    """One block: ``form.assemble(*bases, **kwargs)`` as scikit-fem gives it
    (CSR matrix, vector or number), by the fast path when a basis is
    compact. fast: None (default) the fast path where it applies, else
    scikit-fem's loop with a warning; True refuses what it cannot do;
    False always scikit-fem's loop."""
    compact = any(_is_compact(b) for b in bases if b is not None)
    kind = BilinearForm if isinstance(form, BilinearForm) else (
        LinearForm if isinstance(form, LinearForm) else None)
    if fast is False or not compact or kind is None or form.dtype != np.float64:
        if fast and compact:
            raise ValueError(f"no fast path for a {type(form).__name__} of dtype {form.dtype}")
        return form.assemble(*bases, **kwargs)
    try:
        if kind is BilinearForm:
            if len(bases) not in (1, 2):
                raise TypeError(f"a bilinear form takes one or two bases, got {len(bases)}")
            return _bilinear(form, bases[0], bases[1] if len(bases) == 2 else None, kwargs)
        if len(bases) != 1:
            raise TypeError(f"a linear form takes one basis, got {len(bases)}")
        return _linear(form, bases[0], kwargs)
    except NotFirstOrder as why:
        if fast:
            raise ValueError(f"no fast path for {form.form.__name__!r}: {why}") from None
        warnings.warn(f"{form.form.__name__!r} goes through scikit-fem's loop over pairs of "
                      f"local DOFs (slow on EFG cells): {why}", stacklevel=3)
        return form.assemble(*bases, **kwargs)


def _as_coo(value) -> COOData:
    if isinstance(value, csr_matrix) or hasattr(value, "tocoo"):
        c = value.tocoo()
        return COOData(np.array([c.row, c.col]), c.data, c.shape, None)
    value = np.asarray(value)
    if value.ndim == 1:
        return COOData(np.arange(value.size)[None], value, value.shape, None)
    return COOData(np.zeros((0, 1), dtype=np.int64), value.reshape(1), (), None)


def asm(form: Form | Any, *args, to=None, fast: bool | None = None, **kwargs) -> Any:
    """``skfem.asm``, fast on EFG, interface and EFG facet bases for any
    first-order bilinear or linear form (see the module's docstring).

    Same arguments and results as scikit-fem's: a form (or a plain function
    of 1–3 arguments), the bases (lists of bases are assembled over their
    product and summed, with ``idx`` in ``w``), ``to`` to combine the
    blocks (default: their sum as CSR, vector or number) and keyword fields
    for ``w``. ``fast`` as in :func:`assemble`.
    """
    if not isinstance(form, Form) and callable(form):
        nargs = form.__code__.co_argcount
        if not 1 <= nargs <= 4:
            raise TypeError(f"a form function takes 1-4 arguments, got {nargs}")
        form = [Functional, LinearForm, BilinearForm, TrilinearForm][nargs - 1](form)
    if not isinstance(form, Form):
        raise TypeError(f"asm expects a scikit-fem form or a function, got {type(form).__name__}")
    if to is None and not any(isinstance(a, list) for a in args):
        return assemble(form, *args, fast=fast, **kwargs)
    lists = [a if isinstance(a, list) else [a] for a in args]
    blocks = (_as_coo(assemble(form, *combo, fast=fast, idx=idx, **kwargs))
              for idx, combo in zip(product(*(range(len(x)) for x in lists)), product(*lists)))
    if to is None:
        out = sum(blocks)
        return out.todefault()
    return to(blocks)


__all__ = ["asm", "assemble", "coefficients", "scalar_functions", "NotFirstOrder"]

"""The crack update of a model: new cracks, only the changed cells rebuilt,
K and the lumped mass patched.

:class:`CrackUpdate` is the only code that changes a model's bases after
it is built. It may write

- ``model.efg``: ``mls.phi``, ``mls.dphi`` and ``dx`` of live slots
  (cells that stay uncut: new functions at the same points and neighbours;
  cells that get cut: emptied, zero weights), ``disc``; its lazy items are
  then refreshed;
- ``model.interface``: ``mls.phi``, ``mls.dphi`` (same points and
  neighbours), ``disc``;
- ``model.efg_cut``: replaced by a new basis, or its cells overwritten in
  place (:func:`~skfem_efg.bases.efg.overwrite`), ``disc``;
- ``model.discontinuities``;
- ``model.cache``: ``pattern`` (dropped when new node pairs appear),
  ``v2c`` (dropped), ``efg_live`` (the live-slot mask of ``model.efg``).

Every in-place write before the patch goes through an
:class:`~skfem_efg.model.journal.UndoJournal`: if an evaluation fails
(e.g. a singular moment matrix) the model is left as it was.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy import ndarray
from scipy.sparse import issparse

from ..assembly import Pattern, node_masses
from ..bases.cutcells import cells_refined, cut_cell_quadrature
from ..bases.discontinuity import Discontinuities
from ..bases.efg import EFGBasis
from ..bases.subsets import concatenate, overwrite, subset, with_functions
from ..partition import EFG
from ..threads import threads_for
from .allocator import release_free_memory
from .cracks import affected_cells, check_discontinuities
from .journal import UndoJournal
from .sieve import changed_cells, changed_functions, sieve, unchanged_cut_cells

if TYPE_CHECKING:
    from .core import Model


class CrackUpdate:
    """Replace the cracks of ``model`` by those of ``new``
    (:class:`Discontinuities` with the model's cavities and options).

    The parts the update builds: ``old_parts`` (cells taken out),
    ``new_parts`` (cells put in) and ``pairs`` ((before, after) of cells
    that keep their points and neighbours).
    """

    def __init__(self, model: Model, new: Discontinuities):
        self.model = model
        self.old = model.discontinuities
        self.new = new
        self.old_parts: list = []
        self.new_parts: list = []
        self.pairs: list = []
        self.journal = UndoJournal()

    @classmethod
    def of(cls, model: Model, cracks) -> CrackUpdate:
        """The update of ``model`` to the cracks ``cracks`` (same cavities and options)."""
        old = model.discontinuities
        if old is None:
            raise ValueError("update_cracks needs a model built with cracks")
        new = Discontinuities(cracks, old.cavities,
                              **model.options.crack.discontinuity_keywords())
        return cls(model, new)

    def run(self, K=None, m: ndarray | None = None,
            inplace: bool = False) -> tuple[object, ndarray | None, ndarray]:
        """(K, m, cells rebuilt): see :meth:`Model.update_cracks`. K and m
        are checked before anything changes: a failure part-way would leave
        the model with the new cracks and the matrices without them."""
        model = self.model
        n = model.N
        if K is not None and not (issparse(K) and K.shape == (n, n)):
            raise ValueError(f"update_cracks: K must be the model's sparse ({n}, {n}) stiffness, "
                             f"got {type(K).__name__} of shape {np.shape(K)}")
        if m is not None and np.shape(m) != (n,):
            raise ValueError(f"update_cracks: m must be the model's lumped mass of shape ({n},), "
                             f"got shape {np.shape(m)}")
        cells = affected_cells(model.mesh, model.partition.kind, model.cloud, self.old, self.new)
        with threads_for(cells.size):
            out = self._apply(cells, K, m, inplace)
        release_free_memory()  # the update's freed parts: back to the system, not kept
        return out

    def _apply(self, cells: ndarray, K, m, inplace: bool):
        model = self.model
        check_discontinuities(model.mesh, model.partition.kind, self.new, self.old)
        affected = cells
        efg = model.efg
        if efg is not None:
            if model.cache.efg_live is None:
                model.cache.efg_live = np.ones(efg.nelems, dtype=bool)
            pos = np.nonzero(np.isin(efg.tind, cells) & model.cache.efg_live)[0]
        else:
            pos = np.zeros(0, dtype=np.int64)
        try:  # evaluate before anything is patched; undo the in-place writes on failure
            self.journal.attribute(model, "discontinuities")
            model.discontinuities = self.new
            cut = (cells_refined(model.mesh, cells, self.new.table, self.new.cavities)
                   if (self.new.cracks or self.new.cavities) and cells.size
                   else np.zeros(0, np.int64))
            cells, hit, keep_cut, old_cut = self._plan_cut_part(cells, cut)
            if pos.size:
                self._live_cells(pos, cut)
            self._revive_cells(cells, cut)
            self._interface_cells(cells)
            new_cut = self._new_cut_part(cells[model.partition.kind[cells] == EFG], cut)
            new_cut_parts = self._cut_changes(old_cut, new_cut)
        except BaseException:
            self.journal.undo()
            for b in (efg, model.interface):
                if b is not None:
                    b.refresh()
            raise
        self.new_parts += new_cut_parts
        pattern = model.cache.pattern  # still valid while it holds the new node pairs
        # live uncut and interface cells keep their neighbours: only the cut
        # part can bring node pairs the pattern lacks
        keep_pattern = pattern is not None and all(pattern.contains(b.nbr) for b in new_cut_parts)
        if K is not None and (self.old_parts or self.new_parts or self.pairs):
            K = self._patch_stiffness(K, keep_pattern, inplace)
        self.old_parts += [b for b, _ in self.pairs]
        self.new_parts += [b for _, b in self.pairs]
        if m is not None:
            m = self._patch_mass(m, inplace)
        self._commit(hit, keep_cut, old_cut, new_cut, keep_pattern)
        return K, m, affected

    def _plan_cut_part(self, cells: ndarray, cut: ndarray):
        """(cells, hit, keep_cut, old_cut): the affected cells without the cut
        cells that keep their rule and weights (not rebuilt), the mask of
        the cut part's cells to rebuild, the cut part when none is
        (``keep_cut``) or else the copy of those to rebuild (``old_cut``)."""
        cutb = self.model.efg_cut
        hit = keep_cut = old_cut = None
        if cutb is not None:
            hit = np.isin(cutb.tind, cells)
            if hit.any():  # cut cells that keep their rule and weights: not rebuilt
                same = unchanged_cut_cells(cutb, np.nonzero(hit)[0], cut, self.old, self.new)
                hit[same] = False
                cells = cells[~np.isin(cells, cutb.tind[same])]
            if not hit.any():
                keep_cut = cutb
            else:  # the cells that stay go in place, or the part is joined anew
                old_cut = subset(cutb, np.nonzero(hit)[0])
        return cells, hit, keep_cut, old_cut

    def _live_cells(self, pos: ndarray, cut: ndarray) -> None:
        """Live uncut cells keep their slot in ``efg`` (same Gauss points, so
        the same neighbours: phi, dphi are overwritten in place); a slot whose
        cell gets cut is emptied (zero weights) and the cell moves to the cut
        part, a small part that is rebuilt by copying."""
        efg, live = self.model.efg, self.model.cache.efg_live
        stays = ~np.isin(efg.tind[pos], cut)
        self.journal.attribute(efg, "disc")
        efg.disc = self.new
        p_in = sieve(efg, pos[stays], self.old, self.new)  # only cells with new weights
        if p_in.size:
            self._reevaluate(efg, p_in)
        gone = pos[~stays]
        if gone.size:
            self.old_parts.append(subset(efg, gone))
            self.journal.cells(efg, gone, self.old_parts[-1], live=live)
            efg.dx[gone] = 0.0
            efg.mls.phi[gone] = 0.0
            efg.mls.dphi[:, gone] = 0.0
            live[gone] = False
        efg.refresh()

    def _revive_cells(self, cells: ndarray, cut: ndarray) -> None:
        """Emptied slots of ``efg`` whose cells (of ``cells``) no longer need
        a rule of their own (no crack cuts them, no tip is near) are filled
        again (the Gauss weights, new functions) and leave the cut part: a
        model updated step by step holds its cells where a fresh build does."""
        model = self.model
        efg, live = model.efg, model.cache.efg_live
        if efg is None or live is None:
            return
        back = np.nonzero(~live & np.isin(efg.tind, cells) & ~np.isin(efg.tind, cut))[0]
        if not back.size:
            return
        self.journal.attribute(efg, "disc")
        efg.disc = self.new
        self.journal.cells(efg, back, subset(efg, back), live=live, was_live=False)
        X = efg.X if efg.X.ndim == 2 else efg.X[:, back]
        det = np.abs(efg.mapping.detDF(X, tind=efg.tind[back]))
        dx = det * np.broadcast_to(efg.W if efg.W.ndim == 1 else efg.W[back], det.shape)
        if self.new.cavities:
            dx = dx * self.new.active(efg.xq[back])
        w = int(efg.mls.nnb[back].max())
        d = efg.shape_functions(efg.xq[back], efg.tind[back], X, where="cell",
                                known=efg.mls.nbr[back, :w])
        if not np.array_equal(d.nbr, efg.mls.nbr[back, :w]):
            raise RuntimeError("neighbour lists changed with the cracks")
        efg.dx[back] = dx
        efg.mls.phi[back, :w] = d.phi
        efg.mls.dphi[:, back, :w] = d.dphi
        live[back] = True
        efg.refresh()
        self.new_parts.append(subset(efg, back))

    def _reevaluate(self, efg: EFGBasis, p_in: ndarray) -> None:
        """New functions of the live cells ``p_in`` of ``efg``, written in place."""
        X = efg.X if efg.X.ndim == 2 else efg.X[:, p_in]
        w = int(efg.mls.nnb[p_in].max())
        d = efg.shape_functions(efg.xq[p_in], efg.tind[p_in], X, where="cell",
                       known=efg.mls.nbr[p_in, :w])
        if not np.array_equal(d.nbr, efg.mls.nbr[p_in, :w]):
            raise RuntimeError("neighbour lists changed with the cracks")
        # only cells whose functions really changed enter the patch (the
        # affected set and the sieve are bounds: the sieve keeps cells
        # where a factor changes but the weight is zero either way)
        diff = changed_functions(efg.mls, p_in, w, d)
        p_ch = p_in[diff]
        if p_ch.size:
            phi, dphi = (d.phi, d.dphi) if diff.all() else (d.phi[diff], d.dphi[:, diff])
            before = subset(efg, p_ch)  # copies, before the overwrite
            self.journal.cells(efg, p_ch, before)
            efg.mls.phi[p_ch, :w] = phi
            efg.mls.dphi[:, p_ch, :w] = dphi
            self.pairs.append((before, with_functions(before, phi, dphi)))

    def _interface_cells(self, cells: ndarray) -> None:
        """Interface cells among ``cells``: never cut, same neighbours,
        rebuilt in place."""
        itf = self.model.interface
        if itf is None or itf.disc is None:
            return
        self.journal.attribute(itf, "disc")
        pi = np.nonzero(np.isin(itf.tind, cells))[0]
        if pi.size:
            before = subset(itf, pi)
            self.journal.cells(itf, pi, before)
            itf.disc = self.new
            X = itf.X if itf.X.ndim == 2 else itf.X[:, pi]
            d = itf.shape_functions(itf.xq[pi], itf.tind[pi], X, where="cell")
            w = d.nbr.shape[1]
            if not np.array_equal(d.nbr, itf.mls.nbr[pi, :w]):
                raise RuntimeError("interface neighbour lists changed with the cracks")
            diff = changed_functions(before.mls, np.arange(pi.size), w, d)
            itf.mls.phi[pi, :w] = d.phi
            itf.mls.dphi[:, pi, :w] = d.dphi
            itf.refresh()
            if diff.any():
                self.pairs.append((subset(before, np.nonzero(diff)[0]), subset(itf, pi[diff])))
        itf.disc = self.new

    def _new_cut_part(self, cells: ndarray, cut: ndarray) -> EFGBasis | None:
        """The cut part's new cells: affected EFG ``cells`` that are cut, and
        those not (or no longer) in a live slot of ``efg`` (with the Gauss rule)."""
        model = self.model
        mesh, efg, new = model.mesh, model.efg, self.new
        live = np.zeros(mesh.nelements, dtype=bool)
        if efg is not None:
            live[efg.tind[model.cache.efg_live]] = True
        rest = cells[~live[cells]]
        rest_cut = rest[np.isin(rest, cut)]
        rest_whole = rest[~np.isin(rest, cut)]
        template = model.efg_cut if model.efg_cut is not None else efg  # same nodes and options

        def part(elements, quadrature):
            if template is None:
                return EFGBasis(mesh, elements=elements, cloud=model.cloud,
                                quadrature=quadrature, cond_max=model.options.efg.cond_max,
                                discontinuities=new)
            return template.on_cells(elements, quadrature, new, cloud=model.cloud)

        pieces = []
        if rest_cut.size:
            n_cut = int(round(np.sqrt(model.efg_quadrature[0].shape[1])))  # points a piece
            pieces.append(part(rest_cut, cut_cell_quadrature(mesh, rest_cut, new.table, n_cut,
                                                                 new.cavities)))
        if rest_whole.size:
            X, W = model.efg_quadrature
            ng = rest_whole.size
            pieces.append(part(rest_whole, (
                np.ascontiguousarray(np.broadcast_to(X[:, None], (2, ng, X.shape[1]))),
                np.ascontiguousarray(np.broadcast_to(W, (ng, W.shape[0]))))))
        return concatenate(pieces) if pieces else None

    def _cut_changes(self, old_cut, new_cut) -> list:
        """Patch only the cut cells that changed: the old ones go to
        ``old_parts``; the new ones are returned."""
        out = []
        if old_cut is not None or new_cut is not None:
            o_ch, n_ch = changed_cells(old_cut, new_cut)
            if o_ch.size:
                self.old_parts.append(subset(old_cut, o_ch))
            if n_ch.size:
                out.append(subset(new_cut, n_ch))
        return out

    def _patch_stiffness(self, K, keep_pattern: bool, inplace: bool):
        """K − Σ_old K_c + Σ_new K_c: ``pairs`` (before, after) of cells that
        keep their points and neighbours go in as one difference; cells only
        taken out or only put in on their own (:meth:`Pattern.add_change`)."""
        model = self.model
        D = model.cell_materials.D
        K = K.tocsr()
        pattern = model.cache.pattern
        in_place = keep_pattern and pattern.fits(K)
        everything = self.old_parts + self.new_parts + [b for pair in self.pairs for b in pair]
        if in_place:
            data = K.data if inplace else K.data.copy()  # same pattern: add in place
            target = pattern
        else:
            target = Pattern([b.nbr for b in everything], model.mesh.nvertices)
            data = np.zeros(target.dcols.size)
        for before, after in self.pairs:
            target.add_change(data, after.nbr, after.nnb, D(after.tind),
                              new=(after.dphi, after.dx), old=(before.dphi, before.dx))
        for b in self.old_parts:
            target.add_change(data, b.nbr, b.nnb, D(b.tind), old=(b.dphi, b.dx))
        for b in self.new_parts:
            target.add_change(data, b.nbr, b.nnb, D(b.tind), new=(b.dphi, b.dx))
        if in_place:
            return K if inplace else target.matrix(data)
        K = (K + target.matrix(data)).tocsr()
        K.sort_indices()
        return K

    def _patch_mass(self, m: ndarray, inplace: bool) -> ndarray:
        """m − Σ_old m_c + Σ_new m_c (the lumped mass, both components)."""
        model = self.model
        m = m if inplace else np.array(m, dtype=float)
        change = np.zeros(model.mesh.nvertices)
        for sign, parts in ((-1.0, self.old_parts), (1.0, self.new_parts)):
            for b in parts:
                change += sign * node_masses(b, model.cell_materials.factor(b.tind, "rho"),
                                             model.options.lumping)
        m[0::2] += change
        m[1::2] += change
        return m

    def _commit(self, hit, keep_cut, old_cut, new_cut, keep_pattern: bool) -> None:
        """The new cut part, the discontinuities of the EFG parts, the caches."""
        model = self.model
        cutb = model.efg_cut
        if old_cut is None:
            model.efg_cut = concatenate([keep_cut, new_cut])
        elif new_cut is not None and overwrite(cutb, np.nonzero(hit)[0], new_cut):
            pass  # the same cells, re-cut in place
        else:  # cells came or went: join the rest and the new ones
            rest_pos = np.nonzero(~hit)[0]
            model.efg_cut = concatenate([subset(cutb, rest_pos) if rest_pos.size else None,
                                         new_cut])
        for b in (model.efg, model.efg_cut):
            if b is not None:
                b.disc = self.new
        if not keep_pattern:
            model.cache.pattern = None
        model.cache.v2c = None

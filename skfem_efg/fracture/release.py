"""Gradual release of a crack advance: the change of K and of the lumped
mass that an advance makes, applied linearly over the steps that follow.

A tip that jumps by Δa frees its new faces at once; the field there is
still that of the old tip, so K read at the new tip right after the jump
is low (on Freund's plate with 1.15 nodal spacings per update, 43 % low),
and it climbs back while the field answers. Released over the n_c steps
until the next advance, K(s) = K_old + s·(K_new − K_old) and
m(s) = m_old + s·(m_new − m_old) with s = j/S at stage j = 0 … S, the new
faces open the way a tip moving at its speed opens them (the explicit-FE
"nodal release" of a moving crack, applied to every entry the advance
changes). Both end points are exact: stage 0 holds K_old and m_old,
stage S K_new and m_new bit for bit.

Stability: for every vector x, xᵀK(s)x / xᵀM(s)x lies between its values
at s = 0 and s = 1 (a mediant of two ratios with positive denominators),
so ω_max of a blend is at most the larger of the two end points': a step
stable on both matrices is stable throughout the release.
"""

from __future__ import annotations

import numpy as np
from numpy import ndarray
from scipy.sparse import csr_matrix


def _keys(indptr: ndarray, indices: ndarray, n: int) -> ndarray:
    """Row-major keys row·n + col of a sorted CSR pattern (increasing)."""
    rows = np.repeat(np.arange(indptr.size - 1, dtype=np.int64), np.diff(indptr))
    return rows * n + indices.astype(np.int64)


class Release:
    """The blend from (K_old, m_old) to (K_new, m_new) in ``stages`` steps.

    Parameters
    ----------
    old : (data, indptr, indices) of K_old (sorted CSR; copies, since the
        crack update may patch K in place) and m_old (N,).
    K_new : the patched stiffness (sorted CSR, pattern ⊇ K_old's).
    m_new : (N,) the patched lumped mass.
    stages : S ≥ 1.

    ``apply(K, m, j)`` writes stage j (0 … S) into K.data and m in place.
    """

    def __init__(self, old: tuple[ndarray, ndarray, ndarray], m_old: ndarray,
                 K_new: csr_matrix, m_new: ndarray, stages: int):
        data, indptr, indices = old
        n = K_new.shape[0]
        if (K_new.indptr.size == indptr.size and K_new.indices.size == indices.size
                and np.array_equal(K_new.indptr, indptr)
                and np.array_equal(K_new.indices, indices)):
            old_on_new = data
        else:  # new node pairs: K_old's entries on K_new's (larger) pattern
            new_keys = _keys(K_new.indptr, K_new.indices, n)
            old_keys = _keys(indptr, indices, n)
            pos = np.searchsorted(new_keys, old_keys)
            if pos.size and (pos.max() >= new_keys.size
                             or not np.array_equal(new_keys[pos], old_keys)):
                raise ValueError("the patched K lost entries of the old K's pattern")
            old_on_new = np.zeros(K_new.data.size)
            old_on_new[pos] = data
        self.pos = np.flatnonzero(K_new.data != old_on_new)
        self.old, self.new = old_on_new[self.pos].copy(), K_new.data[self.pos].copy()
        self.mpos = np.flatnonzero(m_new != m_old)
        self.mold, self.mnew = m_old[self.mpos].copy(), m_new[self.mpos].copy()
        self.stages = int(stages)

    def apply(self, K: csr_matrix, m: ndarray, j: int) -> None:
        """Stage j of S into K.data and m (in place); j = 0 is K_old, m_old
        and j = S is K_new, m_new exactly."""
        if j <= 0 or j >= self.stages:
            K.data[self.pos] = self.old if j <= 0 else self.new
            m[self.mpos] = self.mold if j <= 0 else self.mnew
            return
        s = j / self.stages
        K.data[self.pos] = self.old + s * (self.new - self.old)
        m[self.mpos] = self.mold + s * (self.mnew - self.mold)

    def get_state(self) -> dict[str, ndarray]:
        """The plan as arrays (for a checkpoint)."""
        return {"release_pos": self.pos, "release_old": self.old, "release_new": self.new,
                "release_mpos": self.mpos, "release_mold": self.mold,
                "release_mnew": self.mnew, "release_stages": np.array([self.stages])}

    @classmethod
    def from_state(cls, state: dict[str, ndarray]) -> Release | None:
        """The plan of :meth:`get_state`'s arrays (None when none is stored)."""
        if "release_pos" not in state:
            return None
        self = cls.__new__(cls)
        self.pos = state["release_pos"].astype(np.int64)
        self.old, self.new = state["release_old"], state["release_new"]
        self.mpos = state["release_mpos"].astype(np.int64)
        self.mold, self.mnew = state["release_mold"], state["release_mnew"]
        self.stages = int(state["release_stages"][0])
        return self


def check_release(release: str, stages: int | None, n_c: int) -> tuple[str, int]:
    """(release, stages) checked: stages is 1 for a sudden release."""
    if release not in ("sudden", "gradual"):
        raise ValueError(f"release must be 'sudden' or 'gradual', got {release!r}")
    if release == "sudden":
        if stages not in (None, 1):
            raise ValueError(f"release_stages ({stages}) needs release='gradual'")
        return release, 1
    if stages is None:
        return release, max(k for k in range(1, 11) if n_c % k == 0)
    if int(stages) != stages or stages < 1 or n_c % stages:
        raise ValueError(f"release_stages ({stages}) must be a positive divisor of "
                         f"n_c ({n_c})")
    return release, int(stages)

"""Orthogonalized Fourier polynomials (Maggioli, Melzi, Ovsjanikov, Bronstein, Rodolà,
"Orthogonalized Fourier Polynomials for Signal Approximation and Transfer", Computer Graphics
Forum 40(2), Eurographics 2021): the second-order polynomials in the first K LBO
eigenfunctions, orthonormalised in the mass.

The generators are, in the authors' order (their ``eigprods``: multi-indices sorted
lexicographically), φ_0 … φ_K (φ_0 the constant) followed by the products φ_i φ_j of the
non-constant ones, 1 ≤ i ≤ j ≤ K, as (1,1), (1,2), …, (1,K), (2,2), …, (K,K): K + 1 +
K(K+1)/2 functions. They are orthonormalised one after the other in the M inner product
(Gram–Schmidt, each projection done twice for round-off) and a generator whose part outside
the span of the kept ones has relative M-norm below ``threshold`` is dropped (the authors'
default 1e-2). The result is an M-orthonormal, prefix-ordered basis: its first k' functions
span the first generators that survived.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from shaperep.errors import ShapeRepError
from shaperep.spectral.basis import diagonal_of

#: the authors' threshold for dropping a near-dependent product (``OrthoThresh``)
THRESHOLD = 1e-2


def product_count(K: int) -> int:
    """Generators of order 2 in K non-constant eigenfunctions: K + 1 + K(K+1)/2."""
    return K + 1 + K * (K + 1) // 2


def smallest_K(k: int) -> int:
    """The smallest K whose generator count is ≥ k."""
    K = 0
    while product_count(K) < k:
        K += 1
    return K


def generator_indices(K: int) -> list[tuple[int, int]]:
    """Multi-indices in the authors' order: (0, i) is φ_i itself (i ≤ K), (i, j) with
    1 ≤ i ≤ j ≤ K the product φ_i φ_j."""
    return [(0, i) for i in range(K + 1)] + [(i, j) for i in range(1, K + 1)
                                             for j in range(i, K + 1)]


@dataclass(frozen=True)
class OFPBasis:
    """An orthogonalized Fourier polynomial basis.

    Attributes
    ----------
    functions : (n, k) float64, M-orthonormal: Qᵀ M Q = I.
    indices : the generator (i, j) each function was made from, in order (k entries).
    dropped : the number of generators dropped before the k-th was kept.
    """

    functions: np.ndarray
    indices: list[tuple[int, int]]
    dropped: int


def orthogonalize(phi: np.ndarray, mass: sp.spmatrix, k: int | None,
                  threshold: float = THRESHOLD, block: int = 64) -> OFPBasis | None:
    """The first k orthonormalised generators of the eigenfunctions ``phi`` (n, K+1), φ_0
    the constant, in the M inner product (``mass`` (n, n) SPD); None if fewer than k survive
    the threshold (then K must grow). ``k=None``: every generator that survives (the
    authors' full basis of K eigenfunctions).

    Gram–Schmidt by blocks of ``block`` generators: a block is first made M-orthogonal to the
    kept functions (twice, as matrix products), then its generators are taken one at a time
    (twice again, against the kept ones of the block). A generator is dropped when the
    M-norm of its remainder is below ``threshold`` times its own. With k given, the pass stops
    (None) as soon as more generators were dropped than k leaves room for: the answer is None
    either way, and the search for K (:func:`ofp_basis`) tries many K that fail.
    """
    n, columns = phi.shape
    weights = diagonal_of(mass)

    def m_times(x: np.ndarray) -> np.ndarray:
        return weights[:, None] * x if weights is not None else np.asarray(mass @ x)

    indices = generator_indices(columns - 1)
    wanted = len(indices) if k is None else k
    q = np.empty((n, min(wanted, n)))
    kept: list[tuple[int, int]] = []
    dropped = 0
    for start in range(0, len(indices), block):
        chunk = indices[start:start + block]
        g = np.column_stack([phi[:, j] if i == 0 else phi[:, i] * phi[:, j]
                             for i, j in chunk])
        norms0 = np.sqrt(np.einsum("ij,ij->j", g, m_times(g)))
        g = g / np.where(norms0 > 0, norms0, 1.0)
        m0 = len(kept)
        for _ in range(2):  # against the kept functions of the earlier blocks
            if m0:
                g -= q[:, :m0] @ (q[:, :m0].T @ m_times(g))
        mq = np.empty((len(chunk), n))  # row j: M q of this block's j-th kept function
        for c, index in enumerate(chunk):
            m = len(kept)
            r = g[:, c]
            for _ in range(2):  # against the kept functions of this block
                if m > m0:
                    r = r - q[:, m0:m] @ (mq[:m - m0] @ r)
            norm = float(np.sqrt(r @ m_times(r[:, None])[:, 0])) if norms0[c] > 0 else 0.0
            if norm < threshold:
                dropped += 1
                if k is not None and dropped > len(indices) - wanted:
                    return None  # the generators left cannot make up k any more
                continue
            q[:, m] = r / norm
            mq[m - m0] = m_times(q[:, m:m + 1])[:, 0]
            kept.append(index)
            if len(kept) == q.shape[1]:
                return OFPBasis(q, kept, dropped)
    return OFPBasis(q[:, :len(kept)], kept, dropped) if k is None else None


def ofp_basis(phi_of: Callable[[int], np.ndarray], mass: sp.spmatrix, k: int, n: int,
              threshold: float = THRESHOLD) -> tuple[OFPBasis, int]:
    """The k-function OFP basis with the smallest K that yields k functions: ``phi_of(K)``
    returns the first K + 1 eigenfunctions (n, K+1). Returns the basis and K."""
    K = smallest_K(k)
    while True:
        if n < K + 2:
            raise ShapeRepError(f"no {k} independent eigen-products from K + 1 < n = {n} "
                                "eigenfunctions")
        found = orthogonalize(phi_of(K), mass, k, threshold)
        if found is not None:
            return found, K
        K += 1


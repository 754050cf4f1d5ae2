"""The checks every eigenbasis passes before it is returned: residuals, M-orthonormality
(the whole Gram matrix, or band by band for the engine's bases), ascending order and the one
sign rule. :func:`finalise` applies them to raw pairs (:mod:`shaperep.spectral.eigen`'s
solvers, the fitted bases' Ritz pairs use :func:`relative_residuals`)."""

from __future__ import annotations

import numpy as np
import scipy.linalg
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from shaperep.errors import NumericalError
from shaperep.spectral.basis import Eigenbasis, diagonal_of
from shaperep.spectral.engine.certificate import spectrum_scale
from shaperep.spectral.engine.reference import largest_entry_signs
from shaperep.spectral.threads import thread_map

ORTHONORMALITY_TOL = 1e-8
RESIDUAL_TOL = 1e-6
#: |ΦᵀMΦ − I| above this is re-orthonormalised (Cholesky of the Gram matrix); the check is
#: :data:`ORTHONORMALITY_TOL`
REORTHONORMALISE = 1e-10
#: columns per residual chunk: fixed, so the values do not depend on the number of threads
CHUNK = 32


def times_mass(mass, x: np.ndarray) -> np.ndarray:
    """M x for x (n, k): a diagonal M (the lumped masses) as a row scaling — the same
    products as the sparse one, bit for bit (one term per row), and several times faster for
    hundreds of columns."""
    diag = diagonal_of(mass)
    return diag[:, None] * x if diag is not None else mass @ x


def relative_residuals(stiffness, mass, eigenvalues, eigenvectors,
                       threads: int = 1) -> np.ndarray:
    """Per-pair relative residual ‖Sφ − λMφ‖ / ‖Sφ‖, shape (k,).

    For (near-)null pairs, where ‖Sφ‖ itself is round-off, the ratio is meaningless; there the
    value reported is ‖Sφ − λMφ‖ / (‖S‖₁ ‖φ‖), the normwise backward error. "Near-null" is
    relative to the spectrum's scale (mean diag S / diag M, of the order of the largest
    eigenvalues), not to the pairs returned: with k = 1 the only pair is the null one.
    ``threads``: column chunks computed in that many threads (the values do not depend on it).
    """
    return _residuals(stiffness, mass, eigenvalues, eigenvectors, threads)[0]


def _residuals(stiffness, mass, eigenvalues, eigenvectors,
               threads: int = 1) -> tuple[np.ndarray, np.ndarray | None]:
    """(relative residuals (k,), ρ = ‖M^{-½}(Sφ − λMφ)‖ (k,) or None for a non-diagonal M),
    in chunks of :data:`CHUNK` columns (no n × k temporary), in ``threads`` threads."""
    k = eigenvectors.shape[1]
    diag = diagonal_of(mass)
    inv_diag = 1.0 / diag if diag is not None else None

    def chunk(cols: slice) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
        phi = eigenvectors[:, cols]
        s_phi = stiffness @ phi
        s_sq = np.einsum("ij,ij->j", s_phi, s_phi)
        r = times_mass(mass, phi)  # r = Sφ − λMφ, then r² in place: one chunk temporary
        r *= -eigenvalues[cols]
        r += s_phi
        np.square(r, out=r)
        return r.sum(axis=0), s_sq, (inv_diag @ r if inv_diag is not None else None)

    chunks = [slice(a, min(a + CHUNK, k)) for a in range(0, k, CHUNK)]
    parts = thread_map(chunk, chunks, threads)
    r_norm = np.sqrt(np.concatenate([p[0] for p in parts]))
    s_norm = np.sqrt(np.concatenate([p[1] for p in parts]))
    rho = np.sqrt(np.concatenate([p[2] for p in parts])) if inv_diag is not None else None
    phi_norm = np.ones(k)  # ‖φ‖ enters only the null pairs' backward error
    null = null_pairs(stiffness, mass, eigenvalues)
    if null.any():
        phi_norm[null] = np.linalg.norm(eigenvectors[:, null], axis=0)
    scale = spla.norm(stiffness, 1) * phi_norm
    relative = np.where(null, r_norm / scale, r_norm / np.maximum(s_norm, 1e-300))
    return relative, rho


def banded_orthonormality(mass, eigenvalues, phi, blocks: tuple[int, ...],
                          rho: np.ndarray, threads: int = 1) -> float | None:
    """An upper bound on max |ΦᵀMΦ − I| without the full Gram matrix, for pairs that come in
    bands of consecutive eigenvalues (``blocks``: band sizes, ascending λ) and a diagonal M.

    The blocks of one band and of two neighbouring bands are computed (SYRK on windows of two
    bands: n·k·4m flops for bands of m, against n·k² for the whole Gram matrix); every other
    block is bounded by the exact identity, for r = Sφ − λMφ and S symmetric,

        (λ_j − λ_i) φ_iᵀ M φ_j = φ_jᵀ r_i − φ_iᵀ r_j,
        so |φ_iᵀ M φ_j| ≤ (ρ_i ‖φ_j‖_M + ρ_j ‖φ_i‖_M) / |λ_j − λ_i|,  ρ = ‖M^{-½} r‖,

    which is tiny between bands one band apart. The windows are computed in ``threads``
    threads. Returns None when it cannot vouch for
    :data:`ORTHONORMALITY_TOL` without re-orthonormalising (a computed block above
    :data:`REORTHONORMALISE`, or the bound above the tolerance): the caller then forms the
    whole Gram matrix.
    """
    bounds = np.cumsum((0, *blocks))
    if bounds[-1] != len(eigenvalues) or len(blocks) < 3:
        return None
    sq = np.sqrt(diagonal_of(mass))

    def window(cols: slice) -> tuple[float, np.ndarray]:
        gram = _scaled_gram(sq, phi[:, cols])
        return float(np.abs(gram - np.eye(len(gram))).max()), np.sqrt(np.abs(np.diag(gram)))

    windows = [slice(bounds[a], bounds[a + 2]) for a in range(len(blocks) - 1)]
    explicit, m_norm = 0.0, np.empty(len(eigenvalues))
    blocks_of = thread_map(window, windows, threads)
    for cols, (deviation, norms) in zip(windows, blocks_of, strict=True):
        explicit = max(explicit, deviation)
        m_norm[cols] = norms  # (in window order: a band's later window wins, as in serial)
    if explicit > REORTHONORMALISE:
        return None
    far = 0.0
    for a in range(len(blocks)):
        band_a = slice(bounds[a], bounds[a + 1])
        for b in range(a + 2, len(blocks)):
            band_b = slice(bounds[b], bounds[b + 1])
            gap = float(eigenvalues[band_b].min() - eigenvalues[band_a].max())
            if gap <= 0:
                return None
            far = max(far, (rho[band_a].max() * m_norm[band_b].max()
                            + rho[band_b].max() * m_norm[band_a].max()) / gap)
    deviation = max(explicit, far)
    return deviation if deviation <= ORTHONORMALITY_TOL else None


def null_pairs(stiffness, mass, eigenvalues) -> np.ndarray:
    """(k,) bool: |λ| ≤ 1e-9 × the spectrum's scale (mean of diag S / diag M)."""
    scale = max(float(np.abs(eigenvalues).max(initial=0.0)),
                1e6 * spectrum_scale(stiffness, mass))
    return np.abs(eigenvalues) <= 1e-9 * scale


def mass_gram(mass, phi: np.ndarray) -> np.ndarray:
    """ΦᵀMΦ (k, k): for a diagonal M by SYRK on D^½Φ (:func:`_scaled_gram`), else the sparse
    product."""
    diag = diagonal_of(mass)
    if diag is None:
        return phi.T @ (mass @ phi)
    return _scaled_gram(np.sqrt(diag), phi)


def _scaled_gram(sqrt_mass: np.ndarray, phi: np.ndarray) -> np.ndarray:
    """(D^½Φ)ᵀ(D^½Φ) (k, k) for ``sqrt_mass`` = √diag(M) (n,): SYRK, half the flops of the
    GEMM and symmetric by construction."""
    scaled = sqrt_mass[:, None] * phi
    # NumPy's matmul sees one operand the transpose of the other and calls SYRK (mirroring
    # the triangle), and unlike SciPy's f2py BLAS wrappers it releases the GIL: the windows of
    # banded_orthonormality run in parallel threads
    return scaled.T @ scaled


def finalise(stiffness, mass, eigenvalues, eigenvectors, solver: str,
             seconds: float, blocks: tuple[int, ...] | None = None,
             overwrite: bool = False, threads: int = 1) -> Eigenbasis:
    """Sort, M-orthonormalise if needed, fix signs, check and wrap raw eigenpairs.

    ``overwrite``: the caller hands over ``eigenvectors`` (a solver's own array), so the sign
    rule flips its columns in place instead of in an n × k copy. ``threads``: the residuals'
    chunks and the orthonormality's windows run in that many threads (the results do not
    depend on it).

    ``info["orthonormality"]`` is max |ΦᵀMΦ − I| — measured on the whole Gram matrix, or, for
    pairs computed in bands (``blocks``, the ldlt engine's), an upper bound from the bands'
    own blocks and the residuals (:func:`banded_orthonormality`; ``info["orthonormality_by"]``
    says which). Pairs within :data:`REORTHONORMALISE` of orthonormal are kept as they are
    (re-orthonormalising would cost a second Gram matrix for no accuracy the checks need).
    """
    order = np.argsort(eigenvalues, kind="stable")
    lam = np.asarray(eigenvalues, dtype=np.float64)[order]
    phi = np.asarray(eigenvectors, dtype=np.float64)
    sorted_already = not np.any(order != np.arange(len(order)))
    if not sorted_already:  # (a copy of n × k only when needed)
        phi = phi[:, order]
    relative, rho = _residuals(stiffness, mass, lam, phi, threads)
    deviation = None
    if blocks is not None and sorted_already and rho is not None:
        deviation = banded_orthonormality(mass, lam, phi, blocks, rho, threads)
    checked_by = "bands" if deviation is not None else "gram"
    if deviation is None:
        gram = mass_gram(mass, phi)
        deviation = float(np.abs(gram - np.eye(len(lam))).max())
        if deviation > REORTHONORMALISE:
            try:
                chol = np.linalg.cholesky(gram)
            except np.linalg.LinAlgError:
                raise NumericalError("eigenvectors are linearly dependent in the mass inner "
                                     "product (solver failure)") from None
            phi = scipy.linalg.solve_triangular(chol, phi.T, lower=True, check_finite=False).T
            deviation = float(np.abs(mass_gram(mass, phi) - np.eye(len(lam))).max())
            relative = relative_residuals(stiffness, mass, lam, phi, threads)
    if deviation > ORTHONORMALITY_TOL:
        raise NumericalError(f"eigenvectors are not M-orthonormal (max |ΦᵀMΦ − I| = "
                             f"{deviation:.1e}); the mass matrix may be ill-conditioned")
    signs = np.where((s := largest_entry_signs(phi)) == 0, 1.0, s)
    if np.any(signs < 0):  # (norms and residuals do not change with signs)
        if overwrite or phi is not eigenvectors:  # our array, or one handed over
            phi *= signs
        else:
            phi = phi * signs
    residual = float(relative.max())
    if not np.isfinite(residual) or residual > RESIDUAL_TOL:
        raise NumericalError(f"eigen solver '{solver}' returned inaccurate pairs "
                             f"(max relative residual {residual:.1e} > {RESIDUAL_TOL:.0e})")
    return Eigenbasis(lam, phi, sp.csr_matrix(mass), residual, solver, seconds,
                      {"orthonormality": deviation, "orthonormality_by": checked_by})

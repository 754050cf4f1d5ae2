"""The checks every eigenbasis passes before it is returned: residuals, M-orthonormality
(the whole Gram matrix, or band by band for the engine's bases), ascending order and the one
sign rule. :func:`finalise` applies them to raw pairs (:mod:`shaperep.spectral.eigen`'s
solvers, the fitted bases' Ritz pairs use :func:`relative_residuals`)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from shaperep.errors import NumericalError
from shaperep.spectral.basis import Eigenbasis, diagonal_of, scaled_gram
from shaperep.spectral.engine.certificate import spectrum_scale
from shaperep.spectral.engine.reference import signs_from_extremes
from shaperep.spectral.threads import thread_map

ORTHONORMALITY_TOL = 1e-8
RESIDUAL_TOL = 1e-6
#: |ΦᵀMΦ − I| above this is re-orthonormalised (Cholesky of the Gram matrix); the check is
#: :data:`ORTHONORMALITY_TOL`
REORTHONORMALISE = 1e-10
#: columns per block of a column pass not over bands: fixed, so the values do not depend on
#: the number of threads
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
    return column_pass(stiffness, mass, eigenvalues, eigenvectors, threads=threads).relative


@dataclass(frozen=True)
class ColumnPass:
    """What one pass over Φ's columns gives (:func:`column_pass`).

    Attributes
    ----------
    relative : (k,) relative residuals (:func:`relative_residuals`).
    rho : (k,) ρ = ‖M^{-½}(Sφ − λMφ)‖, or None for a non-diagonal M.
    signs : (k,) the sign rule's signs of the columns
        (:func:`~shaperep.spectral.engine.reference.largest_entry_signs`).
    grams : for a pass over bands, per band b the (m_b, m_b) block Φ_bᵀMΦ_b and the
        (m_b, m_{b+1}) block Φ_bᵀMΦ_{b+1} with the next band ((m_b, 0) for the last);
        None for a pass in plain chunks.
    """

    relative: np.ndarray
    rho: np.ndarray | None
    signs: np.ndarray
    grams: list[tuple[np.ndarray, np.ndarray]] | None = None


def column_pass(stiffness, mass, eigenvalues, eigenvectors, *, threads: int = 1,
                bands: tuple[int, ...] | None = None) -> ColumnPass:
    """The checks' one pass over Φ (n, k), in blocks of columns — the ``bands`` (sizes
    summing to k, consecutive pairs) when given, else :data:`CHUNK` columns — computed in
    ``threads`` threads (the values do not depend on it; no n × k temporary).

    Each block reads its φ once for Sφ and Mφ; from these come r = Sφ − λMφ, ‖r‖, ‖Sφ‖ and
    ρ, beside the columns' extremes for the sign rule, and for bands also the band's M-Gram
    block Φ_bᵀ(MΦ_b) and its product (MΦ_b)ᵀΦ_{b+1} with the next band, which
    :func:`banded_orthonormality` needs (so the orthonormality check costs no second pass
    over Φ). ``bands`` requires a diagonal M.
    """
    k = eigenvectors.shape[1]
    diag = diagonal_of(mass)
    inv_diag = 1.0 / diag if diag is not None else None
    if bands is not None and (diag is None or sum(bands) != k):
        raise ValueError("a pass over bands needs a diagonal mass and band sizes summing to k")
    sizes = bands if bands is not None else (CHUNK,) * -(-k // CHUNK)
    edges = np.minimum(np.cumsum((0, *sizes)), k)

    def block(b: int) -> tuple:
        cols = slice(edges[b], edges[b + 1])
        phi = eigenvectors[:, cols]
        s_phi = stiffness @ phi
        s_sq = np.einsum("ij,ij->j", s_phi, s_phi)
        r = times_mass(mass, phi)  # Mφ, then r = Sφ − λMφ, then r² in place: one temporary
        grams = None
        if bands is not None:  # (MΦ_b)ᵀ[Φ_b Φ_{b+1}]: both blocks in one GEMM
            both = r.T @ eigenvectors[:, edges[b]:edges[min(b + 2, len(sizes))]]
            grams = (both[:, :phi.shape[1]], both[:, phi.shape[1]:])
        r *= -eigenvalues[cols]
        r += s_phi
        np.square(r, out=r)
        return (r.sum(axis=0), s_sq, (inv_diag @ r if inv_diag is not None else None), grams,
                phi.max(axis=0), phi.min(axis=0))

    parts = thread_map(block, range(len(sizes)), threads)
    r_norm = np.sqrt(np.concatenate([p[0] for p in parts]))
    s_norm = np.sqrt(np.concatenate([p[1] for p in parts]))
    rho = np.sqrt(np.concatenate([p[2] for p in parts])) if inv_diag is not None else None
    phi_norm = np.ones(k)  # ‖φ‖ enters only the null pairs' backward error
    null = null_pairs(stiffness, mass, eigenvalues)
    if null.any():
        phi_norm[null] = np.linalg.norm(eigenvectors[:, null], axis=0)
    scale = spla.norm(stiffness, 1) * phi_norm
    relative = np.where(null, r_norm / scale, r_norm / np.maximum(s_norm, 1e-300))
    signs = signs_from_extremes(np.concatenate([p[4] for p in parts]),
                                np.concatenate([p[5] for p in parts]), eigenvectors)
    return ColumnPass(relative, rho, signs,
                      [p[3] for p in parts] if bands is not None else None)


def banded_orthonormality(eigenvalues, bands: tuple[int, ...], rho: np.ndarray,
                          grams: list[tuple[np.ndarray, np.ndarray]]) -> float | None:
    """An upper bound on max |ΦᵀMΦ − I| without the full Gram matrix, for pairs that come in
    bands of consecutive eigenvalues (``bands``: band sizes, ascending λ) and a diagonal M,
    from a :func:`column_pass` over those bands (``rho``, ``grams``).

    The blocks of one band and of two neighbouring bands are computed by the pass (n·k·4m
    flops for bands of m, against n·k² for the whole Gram matrix); every other block is
    bounded by the exact identity, for r = Sφ − λMφ and S symmetric,

        (λ_j − λ_i) φ_iᵀ M φ_j = φ_jᵀ r_i − φ_iᵀ r_j,
        so |φ_iᵀ M φ_j| ≤ (ρ_i ‖φ_j‖_M + ρ_j ‖φ_i‖_M) / |λ_j − λ_i|,  ρ = ‖M^{-½} r‖,

    which is tiny between bands one band apart. Returns None when it cannot vouch for
    :data:`ORTHONORMALITY_TOL` without re-orthonormalising (a computed block above
    :data:`REORTHONORMALISE`, or the bound above the tolerance): the caller then forms the
    whole Gram matrix.
    """
    bounds = np.cumsum((0, *bands))
    if bounds[-1] != len(eigenvalues) or len(bands) < 3 or len(grams) != len(bands):
        return None
    explicit, m_norm = 0.0, np.empty(len(eigenvalues))
    for a, (own, cross) in enumerate(grams):
        explicit = max(explicit, float(np.abs(own - np.eye(len(own))).max()),
                       float(np.abs(cross).max(initial=0.0)))
        m_norm[bounds[a]:bounds[a + 1]] = np.sqrt(np.abs(np.diag(own)))
    if explicit > REORTHONORMALISE:
        return None
    far = 0.0
    for a in range(len(bands)):
        band_a = slice(bounds[a], bounds[a + 1])
        for b in range(a + 2, len(bands)):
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
    """ΦᵀMΦ (k, k): for a diagonal M by SYRK on D^½Φ
    (:func:`~shaperep.spectral.basis.scaled_gram`), else the sparse product."""
    diag = diagonal_of(mass)
    if diag is None:
        return phi.T @ (mass @ phi)
    return scaled_gram(np.sqrt(diag), phi)


def finalise(stiffness, mass, eigenvalues, eigenvectors, solver: str,
             seconds: float, blocks: tuple[int, ...] | None = None,
             overwrite: bool = False, threads: int = 1) -> Eigenbasis:
    """Sort, M-orthonormalise if needed, fix signs, check and wrap raw eigenpairs.

    ``overwrite``: the caller hands over ``eigenvectors`` (a solver's own array), so the sign
    rule flips its columns in place instead of in an n × k copy. ``threads``: the blocks of the
    column pass (:func:`column_pass`) run in that many threads (the results do not depend on
    it).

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
    bands = (blocks if blocks is not None and sorted_already and len(blocks) >= 3
             and sum(blocks) == len(lam) and diagonal_of(mass) is not None else None)
    columns = column_pass(stiffness, mass, lam, phi, threads=threads, bands=bands)
    relative, signs, deviation = columns.relative, columns.signs, None
    if bands is not None and columns.rho is not None and columns.grams is not None:
        deviation = banded_orthonormality(lam, bands, columns.rho, columns.grams)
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
            redone = column_pass(stiffness, mass, lam, phi, threads=threads)
            relative, signs = redone.relative, redone.signs
    if deviation > ORTHONORMALITY_TOL:
        raise NumericalError(f"eigenvectors are not M-orthonormal (max |ΦᵀMΦ − I| = "
                             f"{deviation:.1e}); the mass matrix may be ill-conditioned")
    signs = np.where(signs == 0, 1.0, signs)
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

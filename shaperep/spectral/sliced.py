"""Fast first-k eigenpairs of S φ = λ M φ for a diagonal mass: band-by-band shift-invert.

Measured (docs/performance.md): for k = 300 on the horse, plain ARPACK shift-invert spends ~90 %
of its time inside ARPACK (implicit restarts with BLAS-2 reorthogonalisation of ncv = 2k+1
vectors), not in the linear solves. A restart-free block Krylov method (BLAS-3) needed a Krylov
dimension ~5k to converge the last pairs and was slower. What is fast is to cut the work into
bands (Vallet & Lévy 2008, "Spectral geometry processing with manifold harmonics"): ARPACK for
``band`` ≈ 30–40 pairs at a time around shifts walking up the spectrum, so every ARPACK run has a
small ncv; consecutive bands overlap and are merged at the widest eigenvalue gap in the overlap,
which guarantees no pair is lost or doubled.

* symmetric form: with M = diag(d), C = D^{-1/2} S D^{-1/2} has the same eigenvalues and
  ψ = D^{1/2} φ; each band runs ARPACK in standard mode on T = D^{1/2} (S − σM)^{-1} D^{1/2};
* first band (σ < λ₁, S − σM positive definite): CHOLMOD through ``cholespy``; interior bands
  (indefinite): SuperLU in symmetric mode with the COLAMD ordering. (A minimum-degree ordering
  on Aᵀ+A has ≈ 40 % less fill on the horse but SuperLU's MMD takes 105 s to factor a
  40962-vertex mesh where COLAMD takes 0.6 s, so it is not used.)

Everything is deterministic (seeded start vector).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from shaperep.errors import NumericalError
from shaperep.spectral.arpack import ARPACK_TOL, default_shift, solve_arpack, start_vector
from shaperep.spectral.basis import diagonal_of

BAND = 36


class ShiftInvert:
    """Apply (S − σM)^{-1} to blocks; CHOLMOD (cholespy) when available, else SuperLU."""

    def __init__(self, stiffness: sp.spmatrix, mass_diag: np.ndarray, sigma: float):
        n = stiffness.shape[0]
        a = (sp.csr_matrix(stiffness) - sp.diags(sigma * mass_diag)).tocoo()
        self.n = n
        self.backend = ""
        try:
            import cholespy

            lower = a.row >= a.col
            self._chol = cholespy.CholeskySolverD(
                n, np.ascontiguousarray(a.row[lower], dtype=np.int32),
                np.ascontiguousarray(a.col[lower], dtype=np.int32),
                np.ascontiguousarray(a.data[lower], dtype=np.float64), cholespy.MatrixType.COO)
            self.backend = "cholmod"
        except (ImportError, ValueError, RuntimeError):
            try:
                self._lu = spla.splu(sp.csc_matrix(a), permc_spec="COLAMD")
            except RuntimeError as exc:
                raise NumericalError(f"factorisation of S − σM failed ({exc})") from None
            self.backend = "superlu"

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        rhs = np.ascontiguousarray(rhs, dtype=np.float64)
        if self.backend == "cholmod":
            out = np.empty_like(rhs)
            self._chol.solve(rhs, out)
            return out
        return self._lu.solve(rhs)


class IndefiniteShift:
    """(S − σM)^{-1} for σ inside the spectrum: SuperLU, symmetric mode, COLAMD ordering."""

    def __init__(self, stiffness, mass_diag, sigma):
        a = sp.csc_matrix(sp.csr_matrix(stiffness) - sp.diags(sigma * mass_diag))
        try:
            self._lu = spla.splu(a, permc_spec="COLAMD", diag_pivot_thresh=0.0,
                                 options={"SymmetricMode": True})
        except RuntimeError:
            self._lu = spla.splu(a, permc_spec="COLAMD")
        self.backend = "superlu"

    def solve(self, rhs):
        return self._lu.solve(np.asarray(rhs, dtype=np.float64))


def _band(factor, sq, n, kb, tol, v0):
    def matvec(v):
        v = np.asarray(v, dtype=np.float64).reshape(n, -1)
        return (factor.solve(v * sq[:, None]) * sq[:, None]).reshape(n, -1)

    op = spla.LinearOperator((n, n), matvec=matvec, matmat=matvec, dtype=np.float64)
    mu, y = spla.eigsh(op, kb, which="LM", v0=v0, tol=tol)
    return mu, y


def sliced_eigsh(stiffness, mass_diag, k, sigma0, *, band=BAND, overlap=None, tol=ARPACK_TOL):
    """Band-by-band shift-invert (Vallet & Lévy 2008): the first k eigenpairs as ~k/band
    ARPACK runs of size ``band`` around shifts walking up the spectrum, merged at gaps."""
    stiffness = sp.csr_matrix(stiffness)
    n = stiffness.shape[0]
    d = np.asarray(mass_diag, dtype=np.float64)
    sq = np.sqrt(d)
    v0 = start_vector(n)
    kb = min(band, k)
    ov = overlap if overlap is not None else max(4, kb // 5)
    mu, y = _band(ShiftInvert(stiffness, d, sigma0), sq, n, kb, tol, v0)
    lam = sigma0 + 1.0 / mu
    order = np.argsort(lam)
    lams, vecs = [lam[order]], [y[:, order]]
    top = lams[-1][-1]
    while sum(len(x) for x in lams) < k:
        prev = lams[-1]
        spacing = (prev[-1] - prev[0]) / max(len(prev) - 1, 1)
        sigma = top + (kb / 2 - ov) * spacing
        for _attempt in range(6):
            mu, y = _band(IndefiniteShift(stiffness, d, sigma), sq, n, kb, tol, v0)
            lam = sigma + 1.0 / mu
            order = np.argsort(lam)
            lam, y = lam[order], y[:, order]
            inside = np.flatnonzero(lam <= top)
            if len(inside) >= 2:
                break
            sigma = 0.5 * (sigma + top)  # no overlap: move the shift back and redo the band
        else:
            raise NumericalError("spectrum slicing could not make overlapping bands")
        # cut at the widest gap between consecutive new eigenvalues inside the overlap
        gaps = np.diff(lam[inside]) / np.abs(lam[inside][1:])
        g = int(np.argmax(gaps))
        cut = 0.5 * (lam[inside][g] + lam[inside][g + 1])
        keep_prev = lams[-1] < cut
        lams[-1], vecs[-1] = lams[-1][keep_prev], vecs[-1][:, keep_prev]
        new = lam > cut
        lams.append(lam[new])
        vecs.append(y[:, new])
        top = lam[-1]
    lam = np.concatenate(lams)[:k]
    psi = np.hstack(vecs)[:, :k]
    return lam, psi / sq[:, None]


def solve_sliced(stiffness, mass, k: int) -> tuple[np.ndarray, np.ndarray]:
    """The engine as a solver (diagonal mass; a non-diagonal one goes to the baseline)."""
    diag = diagonal_of(mass)
    if diag is None:
        return solve_arpack(stiffness, mass, k)
    try:
        return sliced_eigsh(stiffness, diag, k, default_shift(stiffness, mass))
    except spla.ArpackNoConvergence as exc:
        raise NumericalError(f"ARPACK did not converge in a band: {len(exc.eigenvalues)} "
                             "eigenpairs found") from None
    except RuntimeError as exc:
        raise NumericalError(f"factorisation of S − σM failed ({exc})") from None

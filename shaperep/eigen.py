"""Generalised symmetric eigenproblems S φ = λ M φ: the first k eigenpairs, checked.

The baseline solver is ARPACK in shift-invert mode (``scipy.sparse.linalg.eigsh`` with a small
negative shift σ, SuperLU factorisation of S − σM), started from a fixed seeded vector so runs
are deterministic. Small problems (n ≤ ``DENSE_LIMIT`` or k ≥ n − 1) use dense LAPACK.

Every returned :class:`Eigenbasis` has eigenvalues ascending, eigenvectors M-orthonormal (checked
to ``ORTHONORMALITY_TOL``), a deterministic sign (largest-magnitude entry positive) and the
maximum relative residual. Further solvers register in :data:`SOLVERS`.

The default solver is ``"sliced"`` (:mod:`shaperep.fast_eigen`): band-by-band shift-invert,
several times faster than the baseline at equal accuracy for a diagonal mass (falls back to the
baseline for a non-diagonal one); see docs/performance.md. BLAS/LAPACK threads are pinned to
``SHAPEREP_BLAS_THREADS`` (default 1) during a solve, so parallel workflow jobs do not
oversubscribe the cores.
"""

from __future__ import annotations

import json
import os
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import scipy.linalg
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from threadpoolctl import threadpool_limits

from shaperep.errors import NumericalError
from shaperep.io import atomic_path

DENSE_LIMIT = 600
ORTHONORMALITY_TOL = 1e-8
RESIDUAL_TOL = 1e-6
ARPACK_TOL = 1e-12
SEED = 20120101


@dataclass(frozen=True, eq=False)
class Eigenbasis:
    """The first k eigenpairs of S φ = λ M φ.

    Attributes
    ----------
    eigenvalues : (k,) float64, ascending, in the units of S / M.
    eigenvectors : (n, k) float64, M-orthonormal: Φᵀ M Φ = I.
    mass : (n, n) sparse SPD, the M the basis is orthonormal in.
    residual : max over j of the relative residual (see :func:`relative_residuals`).
    solver : name of the solver that produced it.
    seconds : wall time of the solve.
    info : free-form provenance (method, parameters, mesh).
    """

    eigenvalues: np.ndarray
    eigenvectors: np.ndarray
    mass: sp.csr_matrix
    residual: float
    solver: str = ""
    seconds: float = 0.0
    info: dict = field(default_factory=dict)

    @property
    def k(self) -> int:
        return int(self.eigenvalues.shape[0])

    @property
    def n(self) -> int:
        return int(self.eigenvectors.shape[0])

    def prefix(self, k: int) -> Eigenbasis:
        """The first k eigenpairs (a basis of size k_max serves every k ≤ k_max)."""
        if not 1 <= k <= self.k:
            raise NumericalError(f"k = {k} is outside [1, {self.k}] for this basis")
        return Eigenbasis(self.eigenvalues[:k], self.eigenvectors[:, :k], self.mass,
                          self.residual, self.solver, self.seconds, dict(self.info))

    def save(self, path: str | Path) -> None:
        """Write an ``.npz`` atomically: eigenvalues (k,), eigenvectors (n, k), mass (n,) when
        diagonal (else its CSR arrays), residual, and JSON metadata."""
        mass = sp.csr_matrix(self.mass)
        arrays: dict[str, np.ndarray] = {
            "eigenvalues": self.eigenvalues,
            "eigenvectors": self.eigenvectors,
            "residual": np.array(self.residual),
            "metadata": np.array(json.dumps({"solver": self.solver, "seconds": self.seconds,
                                             **self.info}, sort_keys=True)),
        }
        if _is_diagonal(mass):
            arrays["mass"] = mass.diagonal()
        else:
            arrays.update(mass_data=mass.data, mass_indices=mass.indices,
                          mass_indptr=mass.indptr)
        with atomic_path(path) as tmp:
            np.savez(tmp, **arrays)

    @classmethod
    def load(cls, path: str | Path) -> Eigenbasis:
        with np.load(path, allow_pickle=False) as z:
            n = z["eigenvectors"].shape[0]
            if "mass" in z:
                mass = sp.diags(z["mass"]).tocsr()
            else:
                mass = sp.csr_matrix((z["mass_data"], z["mass_indices"], z["mass_indptr"]),
                                     shape=(n, n))
            meta = json.loads(str(z["metadata"]))
            solver, seconds = meta.pop("solver", ""), meta.pop("seconds", 0.0)
            return cls(z["eigenvalues"], z["eigenvectors"], mass, float(z["residual"]),
                       solver, seconds, meta)


def diagonal_of(matrix: sp.spmatrix) -> np.ndarray | None:
    """The diagonal (n,) of a sparse matrix that has no off-diagonal entries, else None."""
    coo = sp.coo_matrix(matrix)
    return coo.diagonal() if np.all(coo.row == coo.col) else None


def _is_diagonal(matrix: sp.spmatrix) -> bool:
    return diagonal_of(matrix) is not None


def relative_residuals(stiffness, mass, eigenvalues, eigenvectors) -> np.ndarray:
    """Per-pair relative residual ‖Sφ − λMφ‖ / ‖Sφ‖, shape (k,).

    For (near-)null pairs, where ‖Sφ‖ itself is round-off, the ratio is meaningless; there the
    value reported is ‖Sφ − λMφ‖ / (‖S‖₁ ‖φ‖), the normwise backward error.
    """
    s_phi = stiffness @ eigenvectors
    r = s_phi - (mass @ eigenvectors) * eigenvalues
    r_norm = np.linalg.norm(r, axis=0)
    s_norm = np.linalg.norm(s_phi, axis=0)
    scale = spla.norm(stiffness, 1) * np.linalg.norm(eigenvectors, axis=0)
    null = np.abs(eigenvalues) <= 1e-9 * max(float(np.abs(eigenvalues).max()), 1e-300)
    return np.where(null, r_norm / scale, r_norm / np.maximum(s_norm, 1e-300))


def finalise(stiffness, mass, eigenvalues, eigenvectors, solver: str,
             seconds: float) -> Eigenbasis:
    """Sort, M-orthonormalise if needed, fix signs, check and wrap raw eigenpairs."""
    order = np.argsort(eigenvalues, kind="stable")
    lam = np.asarray(eigenvalues, dtype=np.float64)[order]
    phi = np.asarray(eigenvectors, dtype=np.float64)[:, order]
    gram = phi.T @ (mass @ phi)
    deviation = np.abs(gram - np.eye(len(lam))).max()
    if deviation > 1e-12:
        try:
            chol = np.linalg.cholesky(gram)
        except np.linalg.LinAlgError:
            raise NumericalError("eigenvectors are linearly dependent in the mass inner product "
                                 "(solver failure)") from None
        phi = scipy.linalg.solve_triangular(chol, phi.T, lower=True).T
        gram = phi.T @ (mass @ phi)
        deviation = np.abs(gram - np.eye(len(lam))).max()
    if deviation > ORTHONORMALITY_TOL:
        raise NumericalError(f"eigenvectors are not M-orthonormal (max |ΦᵀMΦ − I| = "
                             f"{deviation:.1e}); the mass matrix may be ill-conditioned")
    rows = np.argmax(np.abs(phi), axis=0)
    signs = np.sign(phi[rows, np.arange(phi.shape[1])])
    phi = phi * np.where(signs == 0, 1.0, signs)
    residual = float(relative_residuals(stiffness, mass, lam, phi).max())
    if not np.isfinite(residual) or residual > RESIDUAL_TOL:
        raise NumericalError(f"eigen solver '{solver}' returned inaccurate pairs "
                             f"(max relative residual {residual:.1e} > {RESIDUAL_TOL:.0e})")
    return Eigenbasis(lam, phi, sp.csr_matrix(mass), residual, solver, seconds)


def check_problem(stiffness, mass, k: int) -> None:
    """Raise :class:`NumericalError` for shapes, k, or a mass that is not positive."""
    n = stiffness.shape[0]
    if stiffness.shape != (n, n) or mass.shape != (n, n):
        raise NumericalError(f"stiffness {stiffness.shape} and mass {mass.shape} must be n×n")
    if not 1 <= k <= n:
        raise NumericalError(f"k = {k} must be between 1 and the number of vertices ({n})")
    diag = mass.diagonal()
    if not np.all(np.isfinite(diag)) or np.any(diag <= 0):
        raise NumericalError(f"mass matrix is not positive definite ({int((diag <= 0).sum())} "
                             "non-positive diagonal entries; is ε = 0 on a flat region?)")


def default_shift(stiffness, mass) -> float:
    """A small negative shift σ = −1e-6 · mean(diag S / diag M), far below λ₁ yet safe."""
    ratio = stiffness.diagonal() / mass.diagonal()
    return -1e-6 * float(np.mean(ratio))


def start_vector(n: int) -> np.ndarray:
    return np.random.default_rng(SEED).standard_normal(n)


def solve_dense(stiffness, mass, k: int) -> tuple[np.ndarray, np.ndarray]:
    lam, phi = scipy.linalg.eigh(stiffness.toarray(), mass.toarray(), subset_by_index=[0, k - 1])
    return lam, phi


def solve_arpack(stiffness, mass, k: int) -> tuple[np.ndarray, np.ndarray]:
    """Baseline: ARPACK shift-invert with SuperLU, fixed start vector."""
    sigma = default_shift(stiffness, mass)
    try:
        return spla.eigsh(sp.csc_matrix(stiffness), k, M=sp.csc_matrix(mass), sigma=sigma,
                          which="LM", v0=start_vector(stiffness.shape[0]), tol=ARPACK_TOL)
    except spla.ArpackNoConvergence as exc:
        raise NumericalError(f"ARPACK did not converge: {len(exc.eigenvalues)} of {k} "
                             "eigenpairs found") from None
    except RuntimeError as exc:  # SuperLU: "Factor is exactly singular"
        raise NumericalError(f"factorisation of S − σM failed ({exc})") from None


def solve_sliced(stiffness, mass, k: int) -> tuple[np.ndarray, np.ndarray]:
    """Fast engine: band-by-band shift-invert (diagonal mass), else the baseline."""
    from shaperep.fast_eigen import sliced_eigsh

    if not _is_diagonal(mass):
        return solve_arpack(stiffness, mass, k)
    try:
        return sliced_eigsh(stiffness, mass.diagonal(), k, default_shift(stiffness, mass))
    except spla.ArpackNoConvergence as exc:
        raise NumericalError(f"ARPACK did not converge in a band: {len(exc.eigenvalues)} "
                             "eigenpairs found") from None
    except RuntimeError as exc:
        raise NumericalError(f"factorisation of S − σM failed ({exc})") from None


def blas_threads() -> int:
    """Threads for BLAS/LAPACK during a solve: ``SHAPEREP_BLAS_THREADS`` (default 1)."""
    try:
        return max(1, int(os.environ.get("SHAPEREP_BLAS_THREADS", "1")))
    except ValueError:
        return 1


Solver = Callable[[sp.spmatrix, sp.spmatrix, int], tuple[np.ndarray, np.ndarray]]
SOLVERS: dict[str, Solver] = {"arpack": solve_arpack, "dense": solve_dense,
                              "sliced": solve_sliced}
DEFAULT_SOLVER = "sliced"


def solve_eigenbasis(stiffness, mass, k: int, solver: str | None = None) -> Eigenbasis:
    """First k eigenpairs of S φ = λ M φ (S PSD, M SPD), as a checked :class:`Eigenbasis`."""
    stiffness, mass = sp.csr_matrix(stiffness), sp.csr_matrix(mass)
    check_problem(stiffness, mass, k)
    n = stiffness.shape[0]
    name = solver or DEFAULT_SOLVER
    if n <= DENSE_LIMIT or k >= n - 1:
        name = "dense"
    if name not in SOLVERS:
        raise NumericalError(f"unknown eigen solver {name!r}; known: {', '.join(SOLVERS)}")
    with threadpool_limits(limits=blas_threads()):
        start = time.perf_counter()
        lam, phi = SOLVERS[name](stiffness, mass, k)
        seconds = time.perf_counter() - start
        return finalise(stiffness, mass, lam, phi, name, seconds)

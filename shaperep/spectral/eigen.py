"""Generalised symmetric eigenproblems S φ = λ M φ: the first k eigenpairs, checked.

:func:`solve_eigenbasis` is the one entry point. It checks the problem, solves it on a
well-scaled copy (S and M divided by powers of two near their mean diagonals, so a mesh in
any units between ~1e-100 and ~1e100 gives the solver O(1) numbers and the map back is exact),
and returns an :class:`~shaperep.spectral.basis.Eigenbasis` with eigenvalues ascending,
eigenvectors M-orthonormal (checked to :data:`ORTHONORMALITY_TOL`), a deterministic sign
(largest-magnitude entry positive) and the maximum relative residual (checked to
:data:`RESIDUAL_TOL`).

Solvers (:data:`SOLVERS`):

- ``ldlt`` (the default): verified spectrum slicing (:mod:`shaperep.spectral.slicing`) — LDLᵀ
  inertia counts plan the bands, which run in ``threads`` worker processes; the symbolic
  ordering of the last solve is reused when the sparsity pattern repeats (every α of one
  mesh);
- ``sliced``: the previous engine, band-by-band shift-invert merged at gaps
  (:mod:`shaperep.spectral.sliced`), kept as a named option;
- ``arpack``: the baseline, ARPACK shift-invert with SuperLU (:mod:`shaperep.spectral.arpack`);
- ``dense``: LAPACK, used automatically for n ≤ :data:`DENSE_LIMIT` or k ≥ n − 1.

``threads`` is the job's CPU budget: the worker processes of ``ldlt`` (default
:data:`DEFAULT_WORKERS`), the BLAS/LAPACK threads of the others (default
:data:`DEFAULT_THREADS`).
"""

from __future__ import annotations

import math
import os
import time
from collections.abc import Callable

import numpy as np
import scipy.linalg
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from threadpoolctl import threadpool_limits

from shaperep.errors import NumericalError, ShapeRepError
from shaperep.spectral.arpack import solve_arpack, solve_dense
from shaperep.spectral.basis import Eigenbasis, diagonal_of
from shaperep.spectral.sliced import solve_sliced

DENSE_LIMIT = 600
ORTHONORMALITY_TOL = 1e-8
RESIDUAL_TOL = 1e-6
#: BLAS threads of a solve when none are given (benchmarks/bench_threads.py measures 1 vs 2).
DEFAULT_THREADS = 1
#: worker processes of a process-parallel engine when none are given: both cores of the
#: 2-core target (each worker single-threaded, so no BLAS oversubscription)
DEFAULT_WORKERS = min(2, os.cpu_count() or 1)

_LAST_ORDERING: list = [None]  # the ldlt engine's symbolic analysis, reused across α


def solve_ldlt(stiffness, mass, k: int, threads: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """The spectrum-slicing engine with ``threads`` workers; the previous solve's ordering is
    offered for reuse (the engine ignores it when the pattern differs)."""
    from shaperep.spectral.slicing import eigsh_sliced

    result = eigsh_sliced(stiffness, mass, k, workers=threads, ordering=_LAST_ORDERING[0])
    _LAST_ORDERING[0] = result.ordering
    return result.eigenvalues, np.array(result.eigenvectors)


Solver = Callable[..., tuple[np.ndarray, np.ndarray]]
SOLVERS: dict[str, Solver] = {"ldlt": solve_ldlt, "sliced": solve_sliced,
                              "arpack": solve_arpack, "dense": solve_dense}
#: solvers that take the job's threads as worker processes (the others get BLAS threads)
PROCESS_PARALLEL = {"ldlt"}
DEFAULT_SOLVER = "ldlt"


def check_solver(name: str | None) -> str:
    """The solver's name (default: :data:`DEFAULT_SOLVER`); an unknown one is an error."""
    name = name or DEFAULT_SOLVER
    if name not in SOLVERS:
        raise ShapeRepError(f"unknown eigen solver {name!r}; known: {', '.join(SOLVERS)}")
    return name


def times_mass(mass, x: np.ndarray) -> np.ndarray:
    """M x for x (n, k): a diagonal M (the lumped masses) as a row scaling — the same
    products as the sparse one, bit for bit (one term per row), and several times faster for
    hundreds of columns."""
    diag = diagonal_of(mass)
    return diag[:, None] * x if diag is not None else mass @ x


def relative_residuals(stiffness, mass, eigenvalues, eigenvectors) -> np.ndarray:
    """Per-pair relative residual ‖Sφ − λMφ‖ / ‖Sφ‖, shape (k,).

    For (near-)null pairs, where ‖Sφ‖ itself is round-off, the ratio is meaningless; there the
    value reported is ‖Sφ − λMφ‖ / (‖S‖₁ ‖φ‖), the normwise backward error.
    """
    s_phi = stiffness @ eigenvectors
    r = s_phi - times_mass(mass, eigenvectors) * eigenvalues
    r_norm = np.linalg.norm(r, axis=0)
    s_norm = np.linalg.norm(s_phi, axis=0)
    scale = spla.norm(stiffness, 1) * np.linalg.norm(eigenvectors, axis=0)
    null = np.abs(eigenvalues) <= 1e-9 * max(float(np.abs(eigenvalues).max()), 1e-300)
    return np.where(null, r_norm / scale, r_norm / np.maximum(s_norm, 1e-300))


def largest_entry_signs(phi: np.ndarray) -> np.ndarray:
    """Sign (k,) of each column's entry of largest magnitude — the first such, as
    ``np.argmax(|φ|, axis=0)`` picks — or 0 for a zero column. From the column maxima and
    minima (reductions along the rows: ~10× faster than an argmax over axis 0 of an (n, k)
    C-ordered array); an exact tie |max| = |min| falls back to the argmax."""
    high, low = phi.max(axis=0), phi.min(axis=0)
    signs = np.where(high > -low, 1.0, np.where(high < -low, -1.0, 0.0))
    ties = np.flatnonzero((high == -low) & (high != 0))
    if ties.size:
        rows = np.argmax(np.abs(phi[:, ties]), axis=0)
        signs[ties] = np.sign(phi[rows, ties])
    return signs


def finalise(stiffness, mass, eigenvalues, eigenvectors, solver: str,
             seconds: float) -> Eigenbasis:
    """Sort, M-orthonormalise if needed, fix signs, check and wrap raw eigenpairs."""
    order = np.argsort(eigenvalues, kind="stable")
    lam = np.asarray(eigenvalues, dtype=np.float64)[order]
    phi = np.asarray(eigenvectors, dtype=np.float64)
    if np.any(order != np.arange(len(order))):  # (a copy of n × k only when needed)
        phi = phi[:, order]
    gram = phi.T @ times_mass(mass, phi)
    deviation = np.abs(gram - np.eye(len(lam))).max()
    if deviation > 1e-12:
        try:
            chol = np.linalg.cholesky(gram)
        except np.linalg.LinAlgError:
            raise NumericalError("eigenvectors are linearly dependent in the mass inner product "
                                 "(solver failure)") from None
        phi = scipy.linalg.solve_triangular(chol, phi.T, lower=True, check_finite=False).T
        gram = phi.T @ times_mass(mass, phi)
        deviation = np.abs(gram - np.eye(len(lam))).max()
    if deviation > ORTHONORMALITY_TOL:
        raise NumericalError(f"eigenvectors are not M-orthonormal (max |ΦᵀMΦ − I| = "
                             f"{deviation:.1e}); the mass matrix may be ill-conditioned")
    signs = largest_entry_signs(phi)
    phi = phi * np.where(signs == 0, 1.0, signs)
    residual = float(relative_residuals(stiffness, mass, lam, phi).max())
    if not np.isfinite(residual) or residual > RESIDUAL_TOL:
        raise NumericalError(f"eigen solver '{solver}' returned inaccurate pairs "
                             f"(max relative residual {residual:.1e} > {RESIDUAL_TOL:.0e})")
    return Eigenbasis(lam, phi, sp.csr_matrix(mass), residual, solver, seconds)


def check_problem(stiffness, mass, k: int) -> None:
    """Raise :class:`NumericalError` for shapes, k, non-finite entries or a mass that is not
    positive."""
    n = stiffness.shape[0]
    if stiffness.shape != (n, n) or mass.shape != (n, n):
        raise NumericalError(f"stiffness {stiffness.shape} and mass {mass.shape} must be n×n")
    if not 1 <= k <= n:
        raise NumericalError(f"k = {k} must be between 1 and the number of vertices ({n})")
    if not (np.isfinite(stiffness.data).all() and np.isfinite(mass.data).all()):
        raise NumericalError("stiffness or mass has non-finite entries (overflow or NaN in "
                             "the operator)")
    diag = mass.diagonal()
    if np.any(diag <= 0):
        raise NumericalError(f"mass matrix is not positive definite ({int((diag <= 0).sum())} "
                             "non-positive diagonal entries; is ε = 0 on a flat region?)")


def power_of_two_near(values: np.ndarray) -> float:
    """4^j nearest the mean of |values|: dividing by it is exact and its square root too."""
    mean = float(np.mean(np.abs(values)))
    if not math.isfinite(mean) or mean <= 0:
        return 1.0
    return 4.0 ** round(math.log(mean, 4))


def solve_eigenbasis(stiffness, mass, k: int, solver: str | None = None,
                     threads: int | None = None) -> Eigenbasis:
    """First k eigenpairs of S φ = λ M φ (S PSD, M SPD), as a checked :class:`Eigenbasis`.

    Parameters
    ----------
    stiffness, mass : sparse (n, n); see the sign convention in :mod:`shaperep.method`.
    k : number of pairs, 1 ≤ k ≤ n.
    solver : a key of :data:`SOLVERS` (default :data:`DEFAULT_SOLVER`); small problems use
        ``dense`` whatever is asked (the basis's ``solver`` says which ran).
    threads : the solve's CPU budget: worker processes of ``ldlt`` (default
        :data:`DEFAULT_WORKERS`), BLAS/LAPACK threads of the others (default
        :data:`DEFAULT_THREADS`).
    """
    stiffness, mass = sp.csr_matrix(stiffness, dtype=np.float64), sp.csr_matrix(mass,
                                                                                 dtype=np.float64)
    check_problem(stiffness, mass, k)
    name = check_solver(solver)
    n = stiffness.shape[0]
    if n <= DENSE_LIMIT or k >= n - 1:
        name = "dense"
    s_scale = power_of_two_near(stiffness.diagonal())
    m_scale = power_of_two_near(mass.diagonal())
    scaled_s, scaled_m = stiffness / s_scale, mass / m_scale
    threads = threads or (DEFAULT_WORKERS if name in PROCESS_PARALLEL else DEFAULT_THREADS)
    with threadpool_limits(limits=1 if name in PROCESS_PARALLEL else threads):
        start = time.perf_counter()
        if name in PROCESS_PARALLEL:
            lam, phi = SOLVERS[name](scaled_s, scaled_m, k, threads)
        else:
            lam, phi = SOLVERS[name](scaled_s, scaled_m, k)
        seconds = time.perf_counter() - start
        checked = finalise(scaled_s, scaled_m, lam, phi, name, seconds)
    # (S/s) φ' = λ' (M/m) φ'  ⇔  S φ = λ M φ with λ = λ' s/m and φ = φ' / √m; both exact
    # (powers of four), and residuals and orthonormality are invariant under the map
    return Eigenbasis(checked.eigenvalues * (s_scale / m_scale),
                      checked.eigenvectors / math.sqrt(m_scale), mass, checked.residual,
                      name, seconds)

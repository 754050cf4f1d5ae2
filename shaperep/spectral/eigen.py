"""Generalised symmetric eigenproblems S φ = λ M φ: the first k eigenpairs, certified.

:func:`solve_eigenbasis` is the one entry point. It checks the problem, solves it on a
well-scaled copy (S and M divided by powers of two near their mean diagonals, so a mesh in
any units between ~1e-100 and ~1e100 gives the solver O(1) numbers and the map back is exact),
and returns an :class:`~shaperep.spectral.basis.Eigenbasis` with eigenvalues ascending,
eigenvectors M-orthonormal, the package's one sign rule (largest-magnitude entry positive), the
maximum relative residual (the checks and their tolerances: :mod:`shaperep.spectral.checks`)
and an inertia **certificate** that they are the first k
(:mod:`shaperep.spectral.engine.certificate`): whatever solver ran, a dropped copy of a
repeated eigenvalue is repaired (a deflated shift-invert run) or is an error naming the
cluster — never a returned basis. ``basis.info["certificate"]`` records the counts, shifts and
whether k cuts an eigenvalue cluster; ``basis.info["engine"]`` the solver and backend.

Solvers (:data:`SOLVERS`):

- ``ldlt`` (the default): verified spectrum slicing (:mod:`shaperep.spectral.engine`) — LDLᵀ
  inertia counts plan the bands, which run in ``threads`` worker processes;
- ``arpack``: the baseline, ARPACK shift-invert with SuperLU
  (:mod:`shaperep.spectral.engine.reference`), kept as a named option and certified like
  every solver;
- ``dense``: LAPACK, the truth, used automatically for n ≤ :data:`DENSE_LIMIT` or k ≥ n − 1.

``threads`` is the job's CPU budget: the worker processes of ``ldlt`` (default
:data:`DEFAULT_WORKERS`), the BLAS/LAPACK threads of the others (default
:data:`DEFAULT_THREADS`). This is the one place these defaults are stated.

A :class:`SolveCache` passed by the caller (the α search, a fit) keeps the symbolic analyses
of one sparsity pattern across solves; there is no module-level state.
"""

from __future__ import annotations

import math
import os
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from threadpoolctl import threadpool_limits

from shaperep.errors import NumericalError, ShapeRepError
from shaperep.spectral.basis import Eigenbasis
from shaperep.spectral.checks import finalise
from shaperep.spectral.engine import factor as fx
from shaperep.spectral.engine.certificate import (
    Certificate,
    CertificateError,
    InertiaCounter,
    certify,
    missing_pairs,
    spectrum_scale,
)
from shaperep.spectral.engine.reference import (
    DENSE_LIMIT,
    default_shift,
    solve_arpack,
    solve_dense,
)

#: BLAS threads of a solve when none are given (benchmarks/bench_threads.py measures 1 vs 2).
DEFAULT_THREADS = 1
#: worker processes of a process-parallel engine when none are given: both cores of the
#: 2-core target (each worker single-threaded, so no BLAS oversubscription)
DEFAULT_WORKERS = min(2, os.cpu_count() or 1)
MAX_REPAIRS = 2  # deflated repair rounds for pairs a solver dropped


@dataclass(eq=False)
class SolveCache:
    """Symbolic analyses (fill-reducing orderings) of the last pattern, reused by the next
    solve with the same pattern — every α of one mesh. Owned by the caller (one per search or
    fit); an analysis of another pattern is never used (its key is checked)."""

    engine: fx.Ordering | None = None
    counter: fx.Ordering | None = None


@dataclass(eq=False)
class RawPairs:
    """What a solver returns before the checks: eigenvalues (k,), eigenvectors (n, k), the
    factorisation backend, and a certificate if the solver made one."""

    eigenvalues: np.ndarray
    eigenvectors: np.ndarray
    backend: str
    certificate: Certificate | None = None
    #: sizes of the bands of consecutive pairs the solver computed apart (ldlt's spectrum
    #: slices), summing to k; lets :func:`finalise` check orthonormality band by band
    blocks: tuple[int, ...] | None = None


def solve_ldlt(stiffness, mass, k: int, threads: int, cache: SolveCache) -> RawPairs:
    """The spectrum-slicing engine with ``threads`` workers, reusing ``cache``'s ordering."""
    from shaperep.spectral.engine.slicing import eigsh_sliced

    result = eigsh_sliced(stiffness, mass, k, workers=threads, ordering=cache.engine)
    cache.engine = result.ordering
    return RawPairs(result.eigenvalues, np.array(result.eigenvectors),
                    str(result.stats.get("backend", "")), result.certificate,
                    result.stats.get("blocks"))


def _arpack(stiffness, mass, k: int, threads: int, cache: SolveCache) -> RawPairs:
    return RawPairs(*solve_arpack(stiffness, mass, k), "superlu")


def _dense(stiffness, mass, k: int, threads: int, cache: SolveCache) -> RawPairs:
    return RawPairs(*solve_dense(stiffness, mass, k), "lapack")


Solver = Callable[[sp.csr_matrix, sp.csr_matrix, int, int, SolveCache], RawPairs]
SOLVERS: dict[str, Solver] = {"ldlt": solve_ldlt, "arpack": _arpack, "dense": _dense}
#: solvers that take the job's threads as worker processes (the others get BLAS threads)
PROCESS_PARALLEL = {"ldlt"}
DEFAULT_SOLVER = "ldlt"


def check_solver(name: str | None) -> str:
    """The solver's name (default: :data:`DEFAULT_SOLVER`); an unknown one is an error."""
    name = name or DEFAULT_SOLVER
    if name not in SOLVERS:
        raise ShapeRepError(f"unknown eigen solver {name!r}; known: {', '.join(SOLVERS)}")
    return name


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
                     threads: int | None = None, *,
                     cache: SolveCache | None = None) -> Eigenbasis:
    """First k eigenpairs of S φ = λ M φ (S PSD, M SPD), as a checked, certified
    :class:`Eigenbasis`.

    Parameters
    ----------
    stiffness, mass : sparse (n, n); see the sign convention in :mod:`shaperep.method`.
    k : number of pairs, 1 ≤ k ≤ n.
    solver : a key of :data:`SOLVERS` (default :data:`DEFAULT_SOLVER`); small problems use
        ``dense`` whatever is asked (the basis's ``solver`` says which ran).
    threads : the solve's CPU budget: worker processes of ``ldlt`` (default
        :data:`DEFAULT_WORKERS`), BLAS/LAPACK threads of the others (default
        :data:`DEFAULT_THREADS`).
    cache : symbolic analyses to reuse across solves of one pattern (see :class:`SolveCache`).

    Returns
    -------
    Eigenbasis with ``info["certificate"]`` (:class:`Certificate` as a dict, eigenvalue units)
    and ``info["engine"]`` (``{"solver", "backend", "repaired", "orthonormality_by"}``:
    ``"gram"`` or ``"bands"``, how the certificate's orthonormality was checked).

    Raises
    ------
    NumericalError
        For a bad problem, inaccurate pairs, or pairs that are not the first k and could not
        be repaired (the message names the cluster).
    """
    stiffness, mass = sp.csr_matrix(stiffness, dtype=np.float64), sp.csr_matrix(mass,
                                                                                 dtype=np.float64)
    check_problem(stiffness, mass, k)
    name = check_solver(solver)
    n = stiffness.shape[0]
    if n <= DENSE_LIMIT or k >= n - 1:
        name = "dense"
    cache = cache if cache is not None else SolveCache()
    s_scale = power_of_two_near(stiffness.diagonal())
    m_scale = power_of_two_near(mass.diagonal())
    scaled_s, scaled_m = stiffness / s_scale, mass / m_scale
    parallel = name in PROCESS_PARALLEL
    threads = threads or (DEFAULT_WORKERS if parallel else DEFAULT_THREADS)
    # ldlt's workers and its checks (column blocks in `threads` Python threads) each run on one
    # BLAS thread (two OpenBLAS threads spin when the other core is busy: 10–40× slower
    # measured under load); the other solvers and their checks on `threads` BLAS threads
    with threadpool_limits(limits=1 if parallel else threads):
        start = time.perf_counter()
        raw = SOLVERS[name](scaled_s, scaled_m, k, threads, cache)
        seconds = time.perf_counter() - start
        checked, certificate, repaired = _certified(scaled_s, scaled_m, raw, name, seconds,
                                                    cache, threads if parallel else 1)
    # (S/s) φ' = λ' (M/m) φ'  ⇔  S φ = λ M φ with λ = λ' s/m and φ = φ' / √m; both exact
    # (powers of four), and residuals and orthonormality are invariant under the map
    ratio = s_scale / m_scale
    info = {"certificate": certificate.scaled(ratio).as_info(),
            "engine": {"solver": name, "backend": raw.backend, "repaired": repaired,
                       "orthonormality_by": checked.info["orthonormality_by"]}}
    vectors = checked.eigenvectors  # the solver's own array: scaled in place (no n × k copy)
    vectors /= math.sqrt(m_scale)
    return Eigenbasis(checked.eigenvalues * ratio, vectors, mass, checked.residual, name,
                      seconds, info)


def _certified(stiffness, mass, raw: RawPairs, name: str, seconds: float,
               cache: SolveCache, threads: int) -> tuple[Eigenbasis, Certificate, int]:
    """Check the raw pairs (in ``threads`` threads), certify them by inertia counts, and
    repair pairs the solver dropped (up to :data:`MAX_REPAIRS` deflated rounds). Returns the
    basis, its certificate and the number of pairs repaired."""
    k = len(raw.eigenvalues)
    lam, phi = raw.eigenvalues, raw.eigenvectors
    counter: InertiaCounter | None = None
    repaired = 0
    for attempt in range(MAX_REPAIRS + 1):
        checked = finalise(stiffness, mass, lam, phi, name, seconds,
                           raw.blocks if attempt == 0 else None, overwrite=True,
                           threads=threads)
        deviation = float(checked.info["orthonormality"])
        if raw.certificate is not None and attempt == 0:
            c = raw.certificate
            return checked, Certificate(**{**c.as_info(), "residual": checked.residual,
                                           "orthonormality": deviation}), 0
        if counter is None:
            counter = InertiaCounter(stiffness, mass, ordering=cache.counter)
            cache.counter = counter.ordering or cache.counter
        try:
            certificate = certify(checked.eigenvalues, counter,
                                  scale=spectrum_scale(stiffness, mass),
                                  residual=checked.residual, orthonormality=deviation,
                                  counter_name=counter.name, solver=name)
            return checked, certificate, repaired
        except CertificateError as error:
            missing = int(getattr(error, "missing", 0))
            if missing <= 0 or attempt == MAX_REPAIRS:
                raise NumericalError(f"{error}; the basis is not the first {k} eigenpairs "
                                     "and was not returned") from None
            extra_lam, extra_phi = missing_pairs(stiffness, mass, checked.eigenvectors,
                                                 missing, default_shift(stiffness, mass))
            lam = np.concatenate([checked.eigenvalues, extra_lam])
            phi = np.hstack([checked.eigenvectors, extra_phi])
            order = np.argsort(lam, kind="stable")[:k]
            lam, phi = lam[order], phi[:, order]
            repaired += missing
    raise AssertionError("unreachable")  # pragma: no cover

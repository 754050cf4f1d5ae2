"""Generalised symmetric eigenproblems S φ = λ M φ: the first k eigenpairs, certified.

:func:`solve_eigenbasis` is the one entry point. It checks the problem, solves it on a
well-scaled copy (S and M divided by powers of two near their mean diagonals, so a mesh in
any units between ~1e-100 and ~1e100 gives the solver O(1) numbers and the map back is exact),
and returns an :class:`~shaperep.spectral.basis.Eigenbasis` with eigenvalues ascending,
eigenvectors M-orthonormal (checked to :data:`ORTHONORMALITY_TOL`), the package's one sign
rule (largest-magnitude entry positive), the maximum relative residual (checked to
:data:`RESIDUAL_TOL`) and an inertia **certificate** that they are the first k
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
import scipy.linalg
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from threadpoolctl import threadpool_limits

from shaperep.errors import NumericalError, ShapeRepError
from shaperep.spectral.basis import Eigenbasis, diagonal_of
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
    largest_entry_signs,
    solve_arpack,
    solve_dense,
)

ORTHONORMALITY_TOL = 1e-8
RESIDUAL_TOL = 1e-6
#: BLAS threads of a solve when none are given (benchmarks/bench_threads.py measures 1 vs 2).
DEFAULT_THREADS = 1
#: worker processes of a process-parallel engine when none are given: both cores of the
#: 2-core target (each worker single-threaded, so no BLAS oversubscription)
DEFAULT_WORKERS = min(2, os.cpu_count() or 1)
MAX_REPAIRS = 2  # deflated repair rounds for pairs a solver dropped
#: |ΦᵀMΦ − I| above this is re-orthonormalised (Cholesky of the Gram matrix); the check is
#: :data:`ORTHONORMALITY_TOL`
REORTHONORMALISE = 1e-10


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


def times_mass(mass, x: np.ndarray) -> np.ndarray:
    """M x for x (n, k): a diagonal M (the lumped masses) as a row scaling — the same
    products as the sparse one, bit for bit (one term per row), and several times faster for
    hundreds of columns."""
    diag = diagonal_of(mass)
    return diag[:, None] * x if diag is not None else mass @ x


def relative_residuals(stiffness, mass, eigenvalues, eigenvectors) -> np.ndarray:
    """Per-pair relative residual ‖Sφ − λMφ‖ / ‖Sφ‖, shape (k,).

    For (near-)null pairs, where ‖Sφ‖ itself is round-off, the ratio is meaningless; there the
    value reported is ‖Sφ − λMφ‖ / (‖S‖₁ ‖φ‖), the normwise backward error. "Near-null" is
    relative to the spectrum's scale (mean diag S / diag M, of the order of the largest
    eigenvalues), not to the pairs returned: with k = 1 the only pair is the null one.
    """
    return _residuals(stiffness, mass, eigenvalues, eigenvectors)[0]


def _residuals(stiffness, mass, eigenvalues, eigenvectors,
               chunk: int = 64) -> tuple[np.ndarray, np.ndarray | None]:
    """(relative residuals (k,), ρ = ‖M^{-½}(Sφ − λMφ)‖ (k,) or None for a non-diagonal M),
    in chunks of columns (no n × k temporary)."""
    k = eigenvectors.shape[1]
    diag = diagonal_of(mass)
    r_norm, s_norm, phi_norm, rho = (np.empty(k) for _ in range(4))
    for start in range(0, k, chunk):
        cols = slice(start, min(start + chunk, k))
        phi = eigenvectors[:, cols]
        s_phi = stiffness @ phi
        r = s_phi - times_mass(mass, phi) * eigenvalues[cols]
        r_norm[cols] = np.linalg.norm(r, axis=0)
        s_norm[cols] = np.linalg.norm(s_phi, axis=0)
        phi_norm[cols] = np.linalg.norm(phi, axis=0)
        if diag is not None:
            rho[cols] = np.linalg.norm(r / np.sqrt(diag)[:, None], axis=0)
    scale = spla.norm(stiffness, 1) * phi_norm
    relative = np.where(null_pairs(stiffness, mass, eigenvalues), r_norm / scale,
                        r_norm / np.maximum(s_norm, 1e-300))
    return relative, (rho if diag is not None else None)


def banded_orthonormality(mass, eigenvalues, phi, blocks: tuple[int, ...],
                          rho: np.ndarray) -> float | None:
    """An upper bound on max |ΦᵀMΦ − I| without the full Gram matrix, for pairs that come in
    bands of consecutive eigenvalues (``blocks``: band sizes, ascending λ) and a diagonal M.

    The blocks of one band and of two neighbouring bands are computed (SYRK on windows of two
    bands: n·k·4m flops for bands of m, against n·k² for the whole Gram matrix); every other
    block is bounded by the exact identity, for r = Sφ − λMφ and S symmetric,

        (λ_j − λ_i) φ_iᵀ M φ_j = φ_jᵀ r_i − φ_iᵀ r_j,
        so |φ_iᵀ M φ_j| ≤ (ρ_i ‖φ_j‖_M + ρ_j ‖φ_i‖_M) / |λ_j − λ_i|,  ρ = ‖M^{-½} r‖,

    which is tiny between bands one band apart. Returns None when it cannot vouch for
    :data:`ORTHONORMALITY_TOL` without re-orthonormalising (a computed block above
    :data:`REORTHONORMALISE`, or the bound above the tolerance): the caller then forms the
    whole Gram matrix.
    """
    bounds = np.cumsum((0, *blocks))
    if bounds[-1] != len(eigenvalues) or len(blocks) < 3:
        return None
    sq = np.sqrt(diagonal_of(mass))
    explicit, m_norm = 0.0, np.empty(len(eigenvalues))
    for a in range(len(blocks) - 1):
        cols = slice(bounds[a], bounds[a + 2])
        gram = mass_gram(sq * sq, phi[:, cols], diag=sq)
        explicit = max(explicit, float(np.abs(gram - np.eye(len(gram))).max()))
        m_norm[cols] = np.sqrt(np.abs(np.diag(gram)))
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


def mass_gram(mass, phi: np.ndarray, *, diag: np.ndarray | None = None) -> np.ndarray:
    """ΦᵀMΦ (k, k): for a diagonal M by SYRK on D^½Φ (half the flops of the GEMM, symmetric
    by construction), else the sparse product. ``diag`` may pass √diag(M) already taken."""
    sq = diag if diag is not None else diagonal_of(mass)
    if sq is None:
        return phi.T @ (mass @ phi)
    if diag is None:
        sq = np.sqrt(sq)
    # (D^½Φ)ᵀ is Fortran-ordered: SYRK reads it without the copy trans=1 would make
    upper = scipy.linalg.blas.dsyrk(1.0, (sq[:, None] * phi).T, trans=0, lower=0)
    return np.triu(upper) + np.triu(upper, 1).T


def finalise(stiffness, mass, eigenvalues, eigenvectors, solver: str,
             seconds: float, blocks: tuple[int, ...] | None = None) -> Eigenbasis:
    """Sort, M-orthonormalise if needed, fix signs, check and wrap raw eigenpairs.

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
    relative, rho = _residuals(stiffness, mass, lam, phi)
    deviation = None
    if blocks is not None and sorted_already and rho is not None:
        deviation = banded_orthonormality(mass, lam, phi, blocks, rho)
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
            relative = relative_residuals(stiffness, mass, lam, phi)
    if deviation > ORTHONORMALITY_TOL:
        raise NumericalError(f"eigenvectors are not M-orthonormal (max |ΦᵀMΦ − I| = "
                             f"{deviation:.1e}); the mass matrix may be ill-conditioned")
    signs = np.where((s := largest_entry_signs(phi)) == 0, 1.0, s)
    if np.any(signs < 0):
        phi = phi * signs  # (norms and residuals do not change with signs)
    residual = float(relative.max())
    if not np.isfinite(residual) or residual > RESIDUAL_TOL:
        raise NumericalError(f"eigen solver '{solver}' returned inaccurate pairs "
                             f"(max relative residual {residual:.1e} > {RESIDUAL_TOL:.0e})")
    return Eigenbasis(lam, phi, sp.csr_matrix(mass), residual, solver, seconds,
                      {"orthonormality": deviation, "orthonormality_by": checked_by})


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
    threads = threads or (DEFAULT_WORKERS if name in PROCESS_PARALLEL else DEFAULT_THREADS)
    with threadpool_limits(limits=1 if name in PROCESS_PARALLEL else threads):
        start = time.perf_counter()
        raw = SOLVERS[name](scaled_s, scaled_m, k, threads, cache)
        seconds = time.perf_counter() - start
    # the checks: ldlt's are band-sized products, on one BLAS thread (two OpenBLAS threads
    # spin when the other core is busy: 10–40× slower measured under load)
    with threadpool_limits(limits=1 if name in PROCESS_PARALLEL else threads):
        checked, certificate, repaired = _certified(scaled_s, scaled_m, raw, name, seconds,
                                                    cache)
    # (S/s) φ' = λ' (M/m) φ'  ⇔  S φ = λ M φ with λ = λ' s/m and φ = φ' / √m; both exact
    # (powers of four), and residuals and orthonormality are invariant under the map
    ratio = s_scale / m_scale
    info = {"certificate": certificate.scaled(ratio).as_info(),
            "engine": {"solver": name, "backend": raw.backend, "repaired": repaired,
                       "orthonormality_by": checked.info["orthonormality_by"]}}
    return Eigenbasis(checked.eigenvalues * ratio, checked.eigenvectors / math.sqrt(m_scale),
                      mass, checked.residual, name, seconds, info)


def _certified(stiffness, mass, raw: RawPairs, name: str, seconds: float,
               cache: SolveCache) -> tuple[Eigenbasis, Certificate, int]:
    """Check the raw pairs, certify them by inertia counts, and repair pairs the solver
    dropped (up to :data:`MAX_REPAIRS` deflated rounds). Returns the basis, its certificate
    and the number of pairs repaired."""
    k = len(raw.eigenvalues)
    lam, phi = raw.eigenvalues, raw.eigenvectors
    counter: InertiaCounter | None = None
    repaired = 0
    for attempt in range(MAX_REPAIRS + 1):
        checked = finalise(stiffness, mass, lam, phi, name, seconds,
                           raw.blocks if attempt == 0 else None)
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

"""First k eigenpairs of S φ = λ M φ by verified spectrum slicing, bands in parallel.

S (n, n) sparse symmetric positive semidefinite, M (n, n) symmetric positive definite (a
diagonal given as an (n,) array or a sparse matrix, or a general sparse SPD matrix such as the
consistent P1 mass). Eigenvalues are in the units of S / M.

Method (docs/engine.md has the measurements):

1. Sylvester's law of inertia: an LDLᵀ factorisation of S − σM has exactly N(σ) negative
   pivots, N(σ) = number of eigenvalues below σ (:mod:`shaperep.spectral.engine.factor`).
2. Plan: Weyl's law N(λ) ≈ area·λ/4π (area = 1ᵀM1) guesses the top shift t; counts refine it
   until k ≤ N(t) ≤ k + slack; band boundaries σ₀ < σ₁ < … < σ_B = t are spaced evenly in λ
   (Weyl: even counts) and counted; an interval with too many eigenvalues is split.
3. Every interval [σ_j, σ_{j+1}) is an independent band: ARPACK shift-invert at its centre
   asks for its m_j = N(σ_{j+1}) − N(σ_j) eigenvalues (the m_j nearest the centre) plus a
   small margin and keeps those inside; copies of a repeated eigenvalue that single-vector
   Lanczos missed are found by deflated runs (:mod:`shaperep.spectral.engine.bands`). Bands
   run in ``workers`` processes (:mod:`shaperep.spectral.engine.pool`), eigenvectors come
   back through shared memory.
4. Verification: each interval must yield exactly m_j pairs (else it is split and redone);
   N(σ₀) = 0, so the union is exactly the N(t) smallest. Neighbouring bands are checked for
   M-orthogonality (a Rayleigh–Ritz on the pair fixes near-degenerate pairs split by a
   boundary). The result carries the inertia certificate of
   :mod:`shaperep.spectral.engine.certificate` (counts below and above λ_k's cluster, the
   cluster cut by k if any), computed with the engine's own factorisation.

A backend that gives no inertia count (SuperLU pivoting off the diagonal) is replaced by qdldl
for the whole solve, and the result's ``stats["backend"]`` says so; there is no unverified path.

Deterministic: seeded start vector, a plan that does not depend on ``workers``, BLAS pinned to
one thread inside bands, so ``workers=1`` and ``workers=2`` give bitwise equal results.
"""

from __future__ import annotations

import itertools
import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import scipy.linalg
import scipy.sparse as sp
from threadpoolctl import threadpool_limits

from shaperep.errors import NumericalError
from shaperep.spectral.engine import factor as fx
from shaperep.spectral.engine.bands import BandSolver, SlicingError, count
from shaperep.spectral.engine.certificate import Certificate, certify, spectrum_scale
from shaperep.spectral.engine.merge import mass_times_rows, merge_bands
from shaperep.spectral.engine.pardiso import load_pardiso
from shaperep.spectral.engine.pool import Pool, SharedRows
from shaperep.spectral.engine.reference import DENSE_LIMIT, largest_entry_signs

BAND = 30  # target eigenpairs per band
QDLDL_LIMIT = 20_000  # qdldl below this many unknowns, PARDISO (if installed) above
MAX_REPAIRS = 4
RESIDUAL_FAIL = 1e-6  # a band whose pairs are worse than this is redone (split)
TOL = 1e-10  # ARPACK tolerance: 1e-8 leaves band-edge pairs at residuals up to 1e-8


@dataclass(eq=False)
class SlicedResult:
    """Verified first k eigenpairs.

    Attributes
    ----------
    eigenvalues : (k,) float64 ascending.
    eigenvectors : (n, k) float64, M-orthonormal, sign fixed (largest-|entry| positive).
    stats : plan and timings: backend, ordering, shifts, counts, bands, seconds per phase.
    ordering : reusable :class:`~shaperep.spectral.engine.factor.Ordering` (None for dense).
    certificate : the inertia certificate of the k pairs (None for dense: the caller counts).
    """

    eigenvalues: np.ndarray
    eigenvectors: np.ndarray
    stats: dict = field(default_factory=dict)
    ordering: fx.Ordering | None = None
    certificate: Certificate | None = None


def choose_backend(n: int, backend: str = "auto") -> str:
    """The factorisation backend for n unknowns (measured, docs/engine.md).

    qdldl (AMD, no pivoting) below QDLDL_LIMIT; above it MKL PARDISO if installed, else
    SuperLU with METIS (less fill than AMD: faster than qdldl at 40k), else qdldl.
    """
    if backend != "auto":
        if backend not in fx.BACKENDS:
            raise NumericalError(f"unknown backend {backend!r}; known: auto, "
                                 f"{', '.join(fx.BACKENDS)}")
        return backend
    if n < QDLDL_LIMIT and fx.qdldl_available():
        return "qdldl"
    if fx.pardiso_available():
        return "pardiso"
    if fx.metis_available() or not fx.qdldl_available():
        return "superlu"
    return "qdldl"


def _find_top(factor: fx.Factor, k: int, area: float, sigma0: float) -> tuple[float, int, dict]:
    """A shift t with k ≤ N(t) ≤ k + slack, from Weyl's law refined by counts."""
    slack = max(3, k // 50)
    target = k + slack / 2
    t = 4.0 * math.pi * target / area
    counts: dict[float, int] = {}
    below: tuple[float, int] | None = None
    above: tuple[float, int] | None = None
    for _ in range(12):
        t, c = count(factor, t)
        if c is None:
            raise _NoInertiaError
        counts[t] = c
        if k <= c <= k + slack:
            return t, c, counts
        if c < k:
            below = (t, c) if below is None or t > below[0] else below
        else:
            above = (t, c) if above is None or t < above[0] else above
        if below and above:
            (t0, c0), (t1, c1) = below, above
            t = t0 + (target - c0) * (t1 - t0) / max(c1 - c0, 1)
            t = min(max(t, t0 + 0.05 * (t1 - t0)), t1 - 0.05 * (t1 - t0))
        else:
            t = t * target / c if c > 0 else 4 * t
        t = max(t, sigma0 + abs(sigma0))
    if above is None:
        raise SlicingError(f"could not find a shift with at least {k} eigenvalues below it")
    return above[0], above[1], counts


class _NoInertiaError(Exception):
    """The backend gave no inertia count (SuperLU pivoted off the diagonal)."""


def eigsh_sliced(stiffness: sp.spmatrix, mass: sp.spmatrix | np.ndarray, k: int, *,
                 workers: int = 2, backend: str = "auto", tol: float = TOL,
                 ordering: fx.Ordering | None = None, band: int = BAND,
                 shifts: np.ndarray | None = None) -> SlicedResult:
    """The k smallest eigenpairs of S φ = λ M φ, verified by inertia counts.

    Parameters
    ----------
    stiffness : (n, n) sparse symmetric PSD.
    mass : (n,) array (diagonal) or (n, n) sparse SPD.
    k : number of eigenpairs, 1 ≤ k < n.
    workers : processes for the bands (1: in-process); results do not depend on it.
    backend : "auto", "qdldl", "pardiso" or "superlu" (see :func:`choose_backend`).
    tol : ARPACK relative tolerance per band.
    ordering : an :class:`Ordering` from an earlier result with the same sparsity pattern
        (e.g. another α); its symbolic analysis is reused. Ignored if the pattern differs.
    band : target eigenpairs per band.
    shifts : optional ascending band boundaries (> σ₀) replacing the planned ones (expert /
        testing use); the plan is still verified and repaired.

    Returns
    -------
    SlicedResult
    """
    if (ordering is not None and ordering.backend == "pardiso") or (
            choose_backend(np.shape(stiffness)[0], backend) == "pardiso"):
        load_pardiso()  # before the thread limit, so that it applies to MKL too
    with threadpool_limits(limits=1):
        try:
            return _eigsh_sliced(stiffness, mass, k, workers=workers, backend=backend, tol=tol,
                                 ordering=ordering, band=band, shifts=shifts)
        except _NoInertiaError:
            if not fx.qdldl_available():
                raise SlicingError("the factorisation backend gave no inertia count and qdldl "
                                   "is not installed (pip install qdldl)") from None
            result = _eigsh_sliced(stiffness, mass, k, workers=workers, backend="qdldl",
                                   tol=tol, ordering=None, band=band, shifts=shifts)
            result.stats["backend"] = "qdldl (the chosen backend gave no inertia count)"
            return result


def _eigsh_sliced(stiffness, mass, k, *, workers, backend, tol, ordering, band,
                  shifts) -> SlicedResult:
    wall, cpu0 = time.perf_counter(), time.process_time()
    pencil = fx.Pencil.build(stiffness, mass)
    n = pencil.n
    if not 1 <= k < n:
        raise NumericalError(f"k = {k} must be between 1 and n − 1 = {n - 1}")
    mdiag = pencil.m_data[pencil.diag_pos]
    if not np.all(np.isfinite(mdiag)) or np.any(mdiag <= 0):
        raise NumericalError("mass matrix is not positive definite (non-positive diagonal)")
    if n <= DENSE_LIMIT:
        return _dense(pencil, k, wall)  # the caller (solve_eigenbasis) certifies it
    stats: dict[str, Any] = {"n": n, "k": k, "workers": workers, "tol": tol}
    start = time.perf_counter()
    reused = (ordering is not None and ordering.key == pencil.key and ordering.n == n
              and (backend in ("auto", ordering.backend)))
    if not reused:
        ordering = fx.make_ordering(pencil, choose_backend(n, backend))
    assert ordering is not None
    factor = fx.make_factor(pencil, ordering)
    stats.update(backend=ordering.backend, ordering=ordering.method, ordering_reused=reused,
                 analyse_s=time.perf_counter() - start)
    pos = pencil.diag_pos
    sigma0 = -1e-6 * float(np.mean(pencil.s_data[pos] / pencil.m_data[pos]))
    start = time.perf_counter()
    sigma0, n0 = count(factor, sigma0)
    if n0 is None:
        raise _NoInertiaError
    if n0 > 0:
        raise NumericalError(f"S − σ₀M has {n0} negative eigenvalues at σ₀ = {sigma0:.3g}: "
                             "the stiffness matrix is not positive semidefinite")
    area = float(pencil.m_data.sum())
    if shifts is None:
        top, n_top, tried = _find_top(factor, k, area, sigma0)
        nb = 2 * max(1, math.ceil(n_top / (2 * band)))
        bounds = [sigma0, *(top * np.arange(1, nb) / nb), top]
        counts = {sigma0: 0, top: n_top}
    else:
        bounds, tried = [sigma0, *sorted(float(s) for s in shifts if s > sigma0)], {}
        counts = {sigma0: 0}
    stats["plan_s"] = time.perf_counter() - start
    stats["top_counts"] = tried
    rows = SharedRows(int(1.5 * max(k, counts.get(bounds[-1], k))) + 4 * band + 16, n)
    ctx = BandSolver(pencil, factor, rows, tol)
    with Pool(workers, ctx) as pool:
        stats["workers"] = pool.workers
        intervals = _count_and_split(pool, bounds, counts, k, band)
        done = _run_bands(pool, ctx, intervals, counts, k, band)
    stats["worker_cpu_s"] = pool.cpu_seconds
    lam, phi, fixes, all_lam, all_rows = merge_bands(ctx, done, k, pool.workers)
    stats["reorthogonalised_pairs"] = fixes
    start = time.perf_counter()
    certificate = _certify(factor, lam, all_lam, all_rows, done, ctx, ordering.backend)
    stats["check_s"] = time.perf_counter() - start
    signs = largest_entry_signs(phi.T)  # the package's one sign rule, applied in place
    phi[signs < 0] *= -1.0
    _band_stats(stats, done, counts)
    sizes = np.diff(np.minimum(np.cumsum([0] + [r["found"] for r in done]), k))
    stats["blocks"] = tuple(int(m) for m in sizes if m > 0)  # the bands, cut at k
    stats["wall_s"] = time.perf_counter() - wall
    # CPU of the parent (planning, merge, checks: it idles while the workers run) plus the
    # busiest worker: the wall time to expect on an otherwise idle machine
    stats["parent_cpu_s"] = time.process_time() - cpu0 - (
        0.0 if pool.workers > 1 else sum(pool.cpu_seconds))
    stats["critical_path_s"] = stats["parent_cpu_s"] + max(pool.cpu_seconds)
    return SlicedResult(lam, phi.T, stats, ordering, certificate)


def _count_and_split(pool: Pool, bounds: list[float], counts: dict, k: int,
                     band: int) -> list[tuple[float, float]]:
    """Count at every boundary (in the pool); extend above until N ≥ k; split big intervals."""
    for _ in range(16):
        todo = [b for b in bounds if b not in counts]
        for (asked, (used, c)) in zip(todo, pool.map([("count", b) for b in todo]), strict=True):
            if c is None:
                raise _NoInertiaError
            if used != asked:
                bounds[bounds.index(asked)] = used
            counts[used] = c
        bounds = sorted(set(bounds))
        if counts[bounds[-1]] < k:  # the plan stops short: extend by the mean spacing
            spacing = (bounds[-1] - bounds[0]) / max(counts[bounds[-1]], 1)
            bounds.append(bounds[-1] + max(band, k - counts[bounds[-1]]) * spacing)
            continue
        big = [(a, b) for a, b in itertools.pairwise(bounds)
               if counts[b] - counts[a] > 2 * band]
        if not big:
            break
        bounds += [0.5 * (a + b) for a, b in big]
    else:
        raise SlicingError("could not plan bands (counts do not converge)")
    top = next(b for b in bounds if counts[b] >= k)
    bounds = [b for b in bounds if b <= top]
    return [(a, b) for a, b in itertools.pairwise(bounds) if counts[b] > counts[a]]


def _run_bands(pool: Pool, ctx: BandSolver, intervals: list[tuple[float, float]], counts: dict,
               k: int, band: int) -> list[dict]:
    """Solve every interval; an interval whose band fails or misses pairs is split, redone."""
    done: list[dict] = []
    next_row = 0
    for _ in range(MAX_REPAIRS + 1):
        tasks = []
        for lo, hi in intervals:
            m = counts[hi] - counts[lo]
            row0 = next_row if next_row + m <= ctx.rows.rows else -1
            next_row += m if row0 >= 0 else 0
            tasks.append(("band", lo, hi, m, row0))
        tasks.sort(key=lambda task: -task[3])  # largest bands first: shorter makespan
        failed = []
        for res in pool.map(tasks):
            if res["ok"] and res["found"] == res["m"] and res["residual"] <= RESIDUAL_FAIL:
                done.append(res)
            else:
                failed.append((res["lo"], res["hi"]))
        if not failed:
            return sorted(done, key=lambda r: r["lo"])
        mids = [0.5 * (lo + hi) for lo, hi in failed]
        intervals = []
        for (lo, hi), (mid, c) in zip(failed, pool.map([("count", x) for x in mids]),
                                      strict=True):
            if c is None:
                raise _NoInertiaError
            counts[mid] = c
            intervals += [(a, b) for a, b in ((lo, mid), (mid, hi)) if counts[b] > counts[a]]
    raise SlicingError(f"{len(failed)} band(s) still fail verification after {MAX_REPAIRS} "
                       f"repairs, near λ = {failed[0][0]:.6g}")


def _certify(factor: fx.Factor, lam: np.ndarray, all_lam: np.ndarray, all_rows: np.ndarray,
             done: list[dict], ctx: BandSolver, backend: str) -> Certificate:
    """The inertia certificate of the merged pairs (the bands' residuals are checked again on
    the final basis by the caller).

    Below the top boundary t the counts are already known: every interval between counted
    shifts gave exactly as many pairs as Sylvester's count says lie in it, so the computed
    eigenvalues ``all_lam`` (their rows ``all_rows``) are all N(t) eigenvalues below t, each
    matched to a distinct exact one (the caller checks M-orthonormality). N(σ) for σ < t is
    then the number of them below σ, provided no exact eigenvalue matched to a computed one
    can lie on the other side of σ. Computed eigenvalues far from σ (beyond 10³ × the bands'
    relative residual × max(|σ|, scale)) are taken as clear of it; for the few nearer ones —
    the certificate's shifts sit half a cluster window (1e-8 relative) from λ_k's cluster,
    well inside that margin — the bound is computed: for M-orthonormal φ̃ with residuals
    R = SΦ̃ − MΦ̃Λ̃, those p computed eigenvalues match p exact ones within ‖M^{-½}R‖₂ ≤
    ‖M^{-½}R‖_F (Kahan's theorem for the symmetric M^{-½}SM^{-½}), so if each lies more than
    twice that from σ the count stands. Otherwise (or above t, or a non-diagonal M) σ is
    counted by a factorisation. This spares the certificate its two factorisations in the
    usual case (a few sparse products instead).
    """
    residual = max(float(r["residual"]) for r in done)
    scale = spectrum_scale(ctx.stiffness, ctx.mass)
    top = float(done[-1]["hi"])
    order = np.argsort(all_lam, kind="stable")
    below_top = all_lam[order]

    def clear_of(sigma: float, near: np.ndarray) -> bool:
        if ctx.mass_diag is None:
            return False
        # ρ by hand rather than through checks.column_pass: the pencil stores M on S's
        # pattern, so only ctx.mass_diag says that it is diagonal
        rows = all_rows[order[near]]  # (p, n)
        r = ctx.stiffness @ rows.T - mass_times_rows(ctx, rows) * below_top[near]
        bound = float(np.linalg.norm(r / ctx.sq[:, None]))  # ‖M^{-½}R‖_F
        return bool(np.abs(below_top[near] - sigma).min() > 2.0 * bound)

    def counter(sigma: float) -> int:
        rounding = 1e3 * max(residual, 1e-14) * max(abs(sigma), scale)
        near = np.flatnonzero(np.abs(below_top - sigma) <= rounding)
        if sigma < top and (near.size == 0 or clear_of(sigma, near)):
            return int(np.count_nonzero(below_top < sigma))
        _, c = count(factor, sigma)
        if c is None:
            raise _NoInertiaError
        return c

    return certify(lam, counter, scale=scale, residual=residual,
                   orthonormality=float("nan"), counter_name=backend, solver="ldlt")


def _band_stats(stats: dict, done: list[dict], counts: dict) -> None:
    stats["bands"] = len(done)
    stats["shifts"] = [r["sigma"] for r in done]
    stats["intervals"] = [(r["lo"], r["hi"], r["m"]) for r in done]
    stats["counts"] = {float(s): int(c) for s, c in sorted(counts.items())}
    for key in ("factor_s", "solve_s", "arpack_s", "solves", "tightened"):
        stats[key] = sum(r[key] for r in done)
    stats["residual"] = max(r["residual"] for r in done)


def _dense(pencil: fx.Pencil, k: int, wall: float) -> SlicedResult:
    n = pencil.n
    s = sp.csr_matrix((pencil.s_data, pencil.indices, pencil.indptr), (n, n)).toarray()
    m = sp.csr_matrix((pencil.m_data, pencil.indices, pencil.indptr), (n, n)).toarray()
    lam, phi = scipy.linalg.eigh(s, m, subset_by_index=[0, k - 1])
    signs = largest_entry_signs(phi)
    phi *= np.where(signs == 0, 1.0, signs)
    return SlicedResult(lam, phi, {"backend": "dense", "n": n, "k": k,
                                   "wall_s": time.perf_counter() - wall}, None)

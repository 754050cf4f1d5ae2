"""A certificate that k eigenpairs are *the first* k, whatever solver produced them.

Residuals and M-orthonormality prove that the k returned pairs are eigenpairs; they cannot
prove that none was skipped (ARPACK drops copies of a repeated eigenvalue, and a dropped copy
leaves no trace in either check). Sylvester's law of inertia can: an LDLᵀ factorisation of
S − σM has exactly N(σ) negative pivots, N(σ) = the number of eigenvalues below σ. With the
returned eigenvalues λ₁ ≤ … ≤ λ_k and the *cluster* of λ_k (the returned eigenvalues chained to
it by gaps ≤ δ, starting at index i₀), two counts decide:

* σ⁻ = λ_{i₀+1} − δ/2 (in the gap below the cluster): N(σ⁻) must equal i₀ — the pairs below
  the cluster are exactly the first i₀ (none missing, none doubled);
* σ⁺ = λ_k + δ/2 (just above it): N(σ⁺) ≥ k, and N(σ⁺) > k means k *cuts* the cluster — the
  first-k subspace is then not unique (any k − i₀ directions of the cluster's eigenspace are
  an equally valid answer) and the score depends on round-off; the run must say so.

δ = :data:`CLUSTER_RTOL` · max(|λ_k|, λ_ref) with λ_ref a scale of the spectrum (so a null
eigenvalue has a meaningful window). A certificate that fails with N(σ⁻) > i₀ names the
missing eigenvalues; :func:`missing_pairs` repairs them by a deflated shift-invert run, and the
caller re-certifies. Counts come from :mod:`shaperep.spectral.engine.factor` (qdldl, PARDISO or
SuperLU) — or from a dense LDLᵀ (LAPACK ``dsytrf``, Bunch–Kaufman) for small problems.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import asdict, dataclass

import numpy as np
import scipy.linalg
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from shaperep.errors import NumericalError
from shaperep.spectral.engine import factor as fx
from shaperep.spectral.engine.reference import DENSE_LIMIT, SEED

#: eigenvalues closer than this (relative to λ_k) are one cluster: below it the order of the
#: pairs, and so the first-k subspace, is decided by round-off (eigenvalues are accurate to
#: ~1e-12 relative; the issue's truth test compares them to 1e-8)
CLUSTER_RTOL = 1e-8

Counter = Callable[[float], int]


class CertificateError(NumericalError):
    """The returned pairs are not the first k (a missing or doubled eigenvalue)."""


@dataclass(frozen=True)
class Certificate:
    """Proof that the k returned pairs are the first k of S φ = λ M φ.

    Attributes
    ----------
    k : number of pairs certified.
    shift_below, shift_above : σ⁻ and σ⁺ (units of λ).
    count_below, count_above : N(σ⁻) (= ``k_cluster_start``) and N(σ⁺).
    lambda_k : λ_k.
    cluster_cut : True when N(σ⁺) > k — the first-k subspace is not unique.
    k_cluster_start : the number of eigenvalues below λ_k's cluster (a k that ends the
        previous cluster; 0 if the cluster starts the spectrum).
    k_cluster_end : N(σ⁺), the smallest k ≥ this k that ends λ_k's cluster.
    residual : max relative residual of the pairs (from the basis check).
    orthonormality : max |ΦᵀMΦ − I|.
    counter : which factorisation gave the counts ("qdldl", "superlu", "pardiso", "dense").
    lambda_ref : the spectrum scale λ_ref of the cluster window (:func:`cluster_window`).
    """

    k: int
    shift_below: float
    shift_above: float
    count_below: int
    count_above: int
    lambda_k: float
    cluster_cut: bool
    k_cluster_start: int
    k_cluster_end: int
    residual: float
    orthonormality: float
    counter: str
    lambda_ref: float = 0.0

    @property
    def multiplicity(self) -> int:
        """Number of eigenvalues in λ_k's cluster (returned or not)."""
        return self.k_cluster_end - self.k_cluster_start

    def as_info(self) -> dict:
        """JSON-serialisable form (the basis's ``info["certificate"]``)."""
        return asdict(self)

    def scaled(self, factor: float) -> Certificate:
        """The same certificate for the pencil with eigenvalues multiplied by ``factor``."""
        return Certificate(**{**asdict(self), "shift_below": self.shift_below * factor,
                              "shift_above": self.shift_above * factor,
                              "lambda_k": self.lambda_k * factor,
                              "lambda_ref": self.lambda_ref * factor})

    def describe(self) -> str:
        """One line for a user: the cut cluster and the k values that would end it."""
        if not self.cluster_cut:
            return f"k = {self.k} ends a cluster (λ_k = {self.lambda_k:.6g})"
        below = (f"k = {self.k_cluster_start} or " if self.k_cluster_start > 0 else "")
        return (f"k = {self.k} cuts a {self.multiplicity}-fold eigenvalue cluster at "
                f"λ ≈ {self.lambda_k:.6g} (eigenvalues {self.k_cluster_start + 1}–"
                f"{self.k_cluster_end}): the first-{self.k} subspace is not unique and the "
                f"score depends on round-off; {below}k = {self.k_cluster_end} would end it "
                "(k_policy: shrink/extend)")


def spectrum_scale(stiffness: sp.spmatrix, mass: sp.spmatrix) -> float:
    """λ_ref = 1e-6 · mean(diag S / diag M): a scale below λ₂ of any mesh of ≤ ~1e6 vertices
    (diag S / diag M is of the order of the largest eigenvalues), used for the window of a
    null eigenvalue."""
    ratio = np.abs(stiffness.diagonal()) / np.maximum(np.abs(mass.diagonal()), 1e-300)
    return 1e-6 * float(np.mean(ratio))


def cluster_window(lam_k: float, scale: float) -> float:
    """δ: the gap below which two eigenvalues are one cluster."""
    return CLUSTER_RTOL * max(abs(lam_k), scale)


def cluster_start(lam: np.ndarray, delta: float) -> int:
    """i₀: the index of the first eigenvalue chained to λ_k by gaps ≤ δ."""
    i = len(lam) - 1
    while i > 0 and lam[i] - lam[i - 1] <= delta:
        i -= 1
    return i


def certify(lam: np.ndarray, counter: Counter, *, scale: float, residual: float,
            orthonormality: float, counter_name: str, solver: str) -> Certificate:
    """Certify ascending eigenvalues ``lam`` (k,) with inertia counts ``counter(σ) = N(σ)``.

    Raises :class:`CertificateError` naming the cluster when pairs are missing or doubled
    (``.missing`` holds (σ⁻, N(σ⁻) − i₀) for a repair).
    """
    k = len(lam)
    lam_k = float(lam[-1])
    delta = cluster_window(lam_k, scale)
    i0 = cluster_start(lam, delta)
    below, above = float(lam[i0]) - 0.5 * delta, lam_k + 0.5 * delta
    n_below = counter(below)
    n_above = counter(above)
    if n_below != i0 or n_above < k:
        if n_below > i0:
            what = (f"missed {n_below - i0} eigenvalue(s) below λ ≈ {lam[i0]:.6g} "
                    f"(N(σ) = {n_below} eigenvalues lie below σ = {below:.6g}, it returned "
                    f"{i0})")
        elif n_below < i0:
            what = (f"returned {i0 - n_below} pair(s) too many below λ ≈ {lam[i0]:.6g} "
                    f"(N(σ) = {n_below} below σ = {below:.6g}, it returned {i0})")
        else:
            what = (f"returned {k - n_above} copies too many of λ ≈ {lam_k:.6g} "
                    f"(N(σ) = {n_above} below σ = {above:.6g})")
        error = CertificateError(f"eigen solver '{solver}' {what}")
        error.missing = max(n_below - i0, 0) + max(n_above - k, 0)  # type: ignore[attr-defined]
        raise error
    return Certificate(k=k, shift_below=below, shift_above=above, count_below=n_below,
                       count_above=n_above, lambda_k=lam_k, cluster_cut=n_above > k,
                       k_cluster_start=i0, k_cluster_end=n_above, residual=residual,
                       orthonormality=orthonormality, counter=counter_name, lambda_ref=scale)


def cluster_at(eigenvalues: np.ndarray, k: int, certificate: dict | None) -> dict:
    """λ_k's cluster for a prefix k ≤ K of a certified basis of K pairs: ``cluster_cut``,
    ``k_cluster_start``, ``k_cluster_end``. Inside the basis the eigenvalues are complete
    (certified), so the gaps decide; at k = K the certificate's counts do. Without a
    certificate (a fitted, non-eigen basis) the cluster is unknown: ``cluster_cut`` None."""
    lam = np.asarray(eigenvalues, dtype=np.float64)
    if certificate is None or not 1 <= k <= len(lam):
        return {"cluster_cut": None, "k_cluster_start": None, "k_cluster_end": None}
    delta = cluster_window(float(lam[k - 1]), float(certificate.get("lambda_ref", 0.0)))
    start = cluster_start(lam[:k], delta)
    end = k
    while end < len(lam) and lam[end] - lam[end - 1] <= delta:
        end += 1
    if end == len(lam) and int(certificate["k"]) == len(lam):
        end = max(end, int(certificate["k_cluster_end"]))
    return {"cluster_cut": bool(end > k), "k_cluster_start": int(start),
            "k_cluster_end": int(end)}


class InertiaCounter:
    """N(σ) of S − σM from an LDLᵀ; one symbolic analysis reused for every σ (and, through
    ``ordering``, for every pencil with the same pattern: the α search's masses).

    Dense LDLᵀ (Bunch–Kaufman, LAPACK ``dsytrf``: :func:`dense_inertia`) for n ≤ the dense
    limit;
    otherwise the engine's backends, qdldl when the chosen one gives no count.
    """

    def __init__(self, stiffness: sp.spmatrix, mass: sp.spmatrix,
                 ordering: fx.Ordering | None = None, backend: str | None = None):
        self.n = stiffness.shape[0]
        self.ordering: fx.Ordering | None = None
        if self.n <= DENSE_LIMIT:
            self.name = "dense"
            self._dense = (sp.csr_matrix(stiffness).toarray(), sp.csr_matrix(mass).toarray())
            return
        self._pencil = fx.Pencil.build(stiffness, mass)
        reusable = ordering is not None and ordering.key == self._pencil.key
        if reusable and ordering is not None:
            self.ordering = ordering
        else:
            chosen = backend or ("qdldl" if fx.qdldl_available() else "superlu")
            self.ordering = fx.make_ordering(self._pencil, chosen)
        self._factor = fx.make_factor(self._pencil, self.ordering)
        self.name = self.ordering.backend

    def __call__(self, sigma: float) -> int:
        if self.name == "dense":
            s, m = self._dense
            return dense_inertia(s - sigma * m)
        for attempt in range(5):
            shifted = sigma * (1 + attempt * 1e-12) if sigma else sigma + attempt * 1e-300
            try:
                c = self._factor.factor(shifted)
            except fx.FactorError:
                continue
            if c is None and self.ordering is not None and self.ordering.backend != "qdldl":
                self.ordering = fx.make_ordering(self._pencil, "qdldl")
                self._factor = fx.make_factor(self._pencil, self.ordering)
                self.name = f"qdldl ({self.name} gave no inertia)"
                continue
            if c is not None:
                return c
        raise CertificateError(f"S − σM cannot be factored stably at σ = {sigma:.6g} to "
                               "count eigenvalues (the certificate needs an inertia count)")


def dense_inertia(a: np.ndarray) -> int:
    """The number of negative eigenvalues of the symmetric a (n, n), by Sylvester's law from
    its Bunch–Kaufman LDLᵀ (LAPACK ``dsytrf``, lower, with the optimal workspace; what
    ``scipy.linalg.ldl`` calls, without its Python-level unpacking of the permutation — the
    count needs only D). D's 1×1 blocks are the diagonal where ``ipiv > 0``; a 2×2 block starts
    where ``ipiv < 0`` (LAPACK's lower convention, ``ipiv[i] = ipiv[i + 1] < 0``) and has one
    negative eigenvalue when its determinant is negative, two when it is positive with a
    negative trace."""
    n = a.shape[0]
    lwork, _ = scipy.linalg.lapack.dsytrf_lwork(n, lower=1)
    ldu, ipiv, info = scipy.linalg.lapack.dsytrf(a, lower=1, lwork=int(lwork))
    if info < 0:
        raise CertificateError(f"LAPACK dsytrf rejected argument {-info}")
    diag, sub = np.diag(ldu).tolist(), np.diag(ldu, -1).tolist()
    negative, i = 0, 0
    while i < n:
        if ipiv[i] < 0:  # a 2×2 block on rows i, i + 1
            p, q, r = diag[i], sub[i], diag[i + 1]
            det = p * r - q * q
            negative += 1 if det < 0 else (2 if p + r < 0 else 0)
            i += 2
        else:
            negative += diag[i] < 0
            i += 1
    return negative


def missing_pairs(stiffness: sp.spmatrix, mass: sp.spmatrix, phi: np.ndarray, count: int,
                  sigma: float, tol: float = 1e-12) -> tuple[np.ndarray, np.ndarray]:
    """The ``count`` smallest eigenpairs above σ that are M-orthogonal to ``phi`` (n, p):
    shift-invert ARPACK at σ on the deflated operator P (S − σM)⁻¹ M, P = I − ΦΦᵀM (the
    repair of copies a solver dropped). Returns (count,), (n, count)."""
    n = stiffness.shape[0]
    a = sp.csc_matrix(stiffness - sigma * mass)
    lu = spla.splu(a)

    def project(x: np.ndarray) -> np.ndarray:
        return x - phi @ (phi.T @ (mass @ x))

    inv = spla.LinearOperator((n, n), dtype=np.float64,
                              matvec=lambda v: project(lu.solve(np.ravel(v))))
    v0 = project(np.random.default_rng(SEED).standard_normal(n))
    nev = min(count + 2, n - phi.shape[1] - 1)
    lam, vec = spla.eigsh(spla.aslinearoperator(stiffness), nev, M=mass, sigma=sigma,
                          OPinv=inv, which="LM", v0=v0, tol=tol,
                          ncv=min(n - 1, max(2 * nev + 1, 20)))
    order = np.argsort(lam)[:count]
    return lam[order], vec[:, order]

"""Tuned metrics and potentials: a few parameters θ chosen to minimise the score at k.

Two families, one operator form S(θ) φ = λ M(θ) φ with

    S(θ) = W + diag(a ∘ v(θ)),   M(θ) = diag(a ∘ b ∘ exp(2 F θ_c)),   v(θ) = s · B θ_h,

W the cotangent stiffness, a the Voronoi areas, b a fixed base weight (default 1):

- ``tuned-conformal`` (:func:`tuned_conformal`): g̃ = e^{2u} g with u = (α/2) log w + Σ_j β_j ψ_j,
  w = |K| + ε·median|K| (the ``interpolated`` weight) and ψ_j the first m non-constant LBO
  eigenfunctions scaled to max |ψ_j| = 1. The factor ½ makes e^{2u} = w^α e^{2Σβψ}: β = 0 is
  exactly ``interpolated`` at α (mass diag(a_i w_i^α)), α = β = 0 is ``lbo``. The cotangent
  stiffness is conformally invariant in 2-D, so only the mass moves. θ = (α, β_1..β_m), m + 1
  parameters; α ∈ [0, 1], |β_j| ≤ ``beta_max``. (A constant in u only rescales M and leaves every
  projection unchanged, so ψ_0 is left out.)
- ``hamiltonian`` (:func:`hamiltonian`): H = W + A diag(v) (Choukroun, Shtern, Bronstein &
  Kimmel 2018) with the potential v = s Σ_j γ_j χ_j, χ_j a smooth partition of unity of m
  parts (:mod:`.partition`, so χ_j ≥ 0) and γ_j ∈ [0, ``gamma_max``]: v ≥ 0 by construction.
  s = 4πk / area is Weyl's estimate of λ_k, so γ is in units of the truncation eigenvalue.
  m parameters; v = 0 is ``lbo`` (or the base metric).

The score of θ at k (:func:`exact_score`), ``objective``:

- ``frobenius``: Σ_i |x_i − x̂_i|² with the metric projection X̂ = Φ Φᵀ M(θ) X (the paper's
  measure, squared; reported as its square root);
- ``area``: Σ_i a_i |x_i − x̂_i|² with the area-optimal projection (depends on span Φ only).

Gradients (:class:`ReducedScore`): Rayleigh–Ritz in a fixed U (n, p), Euclidean-orthonormal,
spanning the exact eigenvectors at an anchor θ_a: (UᵀS(θ)U) c = μ (UᵀM(θ)U) c is p × p, its
score is exact at θ_a, and its gradient is exact for the reduced problem — the dense
eigenvector derivatives dc_i = Σ_{j≠i} c_j c_jᵀ(dS − μ_i dM)c_i/(μ_i − μ_j) − ½(c_iᵀdM c_i)c_i
backpropagated (adjoint form, no p × p × q tensor). Within-span rotations leave the score
unchanged, so only the pairs i ≤ k < j carry the 1/(μ_i − μ_j) factor; the rest reduces to
−½ sym(CᵀG). With U = I (p = n) the reduced problem *is* the full one (used by the tests).

Driver (:func:`tune`): a trust region of boxes around the anchor. L-BFGS-B minimises the
reduced score inside the box ∩ bounds; one exact solve at the candidate gives the actual
decrease; the step is accepted when the score decreases (the candidate becomes the new anchor)
and the box grows or shrinks with the ratio actual / predicted. Every exact solve is counted.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg
import scipy.sparse as sp
from scipy.optimize import minimize

from shaperep.errors import ShapeRepError
from shaperep.fitting.partition import blas_limited, partition, partition_of_unity
from shaperep.geometry.curvature import gaussian_curvature, regularised_abs
from shaperep.geometry.operators import cotan_stiffness, voronoi_areas
from shaperep.spectral.basis import Eigenbasis
from shaperep.spectral.eigen import solve_eigenbasis
from shaperep.spectral.reduced import symmetric

OBJECTIVES = ("frobenius", "area")


@dataclass(frozen=True)
class Family:
    """A parametrised operator (see the module docstring); θ = (θ_c (q_c,), θ_h (q_h,)).

    Attributes
    ----------
    kind : ``tuned-conformal`` or ``hamiltonian``.
    stiffness : (n, n) W, cotangent stiffness (dimensionless).
    areas : (n,) Voronoi areas a (L²).
    fields : (n, q_c) F, log-conformal fields (u = F θ_c, dimensionless).
    potentials : (n, q_h) B ≥ 0, potential shapes; v = s B θ_h (L⁻²).
    scale : s (L⁻²). base : (n,) b > 0, fixed mass weight.
    lower, upper : (q_c + q_h,) bounds; names : parameter names.
    """

    kind: str
    stiffness: sp.csr_matrix
    areas: np.ndarray
    fields: np.ndarray
    potentials: np.ndarray
    scale: float
    base: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    names: tuple[str, ...]
    info: dict = field(default_factory=dict)

    @property
    def n_params(self) -> int:
        return self.fields.shape[1] + self.potentials.shape[1]

    def split(self, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        theta = np.asarray(theta, dtype=np.float64)
        return theta[:self.fields.shape[1]], theta[self.fields.shape[1]:]

    def mass(self, theta: np.ndarray) -> np.ndarray:
        """Diagonal of M(θ), (n,), in L²."""
        return self.areas * self.base * np.exp(2.0 * (self.fields @ self.split(theta)[0]))

    def potential(self, theta: np.ndarray) -> np.ndarray:
        """v(θ) (n,) in L⁻² (≥ 0 when θ_h ≥ 0)."""
        return self.scale * (self.potentials @ self.split(theta)[1])

    def operators(self, theta: np.ndarray) -> tuple[sp.csr_matrix, sp.csr_matrix]:
        """(S(θ), M(θ)) as sparse (n, n) matrices."""
        stiffness = self.stiffness
        if self.potentials.shape[1]:
            stiffness = (stiffness + sp.diags(self.areas * self.potential(theta))).tocsr()
        return stiffness, sp.diags(self.mass(theta)).tocsr()

    def step_units(self) -> np.ndarray:
        """Per parameter, the θ change that moves u (or v/s) by about one unit (q,)."""
        spread = np.ptp(self.fields, axis=0) / 2.0 if self.fields.shape[1] else np.zeros(0)
        units = np.concatenate([1.0 / np.maximum(spread, 1e-12),
                                1.0 / np.maximum(self.potentials.max(axis=0), 1e-12)])
        return units


def lbo_functions(mesh, m: int, solve: Callable = solve_eigenbasis) -> np.ndarray:
    """The first m non-constant LBO eigenfunctions (n, m), each scaled to max |ψ| = 1."""
    basis = solve(cotan_stiffness(mesh), sp.diags(voronoi_areas(mesh)).tocsr(), m + 1)
    psi = basis.eigenvectors[:, 1:m + 1]
    return psi / np.abs(psi).max(axis=0)


def tuned_conformal(mesh, m: int = 20, *, eps: float = 1e-2, beta_max: float = 1.5,
                    solve: Callable = solve_eigenbasis) -> Family:
    """``tuned-conformal``: u = (α/2) log w + Σ_{j≤m} β_j ψ_j; θ = (α, β), m + 1 parameters."""
    w = regularised_abs(gaussian_curvature(mesh), eps)
    fields = [0.5 * np.log(w)[:, None]]
    if m > 0:
        fields.append(lbo_functions(mesh, m, solve))
    q = m + 1
    return Family("tuned-conformal", cotan_stiffness(mesh), voronoi_areas(mesh),
                  np.hstack(fields), np.zeros((len(w), 0)), 0.0, np.ones(len(w)),
                  np.array([0.0] + [-beta_max] * m), np.array([1.0] + [beta_max] * m),
                  ("alpha", *[f"beta_{j}" for j in range(1, m + 1)]),
                  {"m": m, "eps": eps, "n_params": q})


def hamiltonian(mesh, k: int, m: int = 20, *, gamma_max: float = 2.0,
                partition_method: str = "geodesic", width: float = 0.3,
                base_alpha: float = 0.0, eps: float = 1e-2,
                solve: Callable = solve_eigenbasis) -> Family:
    """``hamiltonian``: H = W + A diag(v), v = (4πk/area) Σ_{j≤m} γ_j χ_j ≥ 0; m parameters.

    ``base_alpha`` > 0 uses the interpolated mass diag(a ∘ w^α) instead of A (H then extends
    ``interpolated`` at that fixed α instead of ``lbo``; the α is not tuned here).
    """
    areas = voronoi_areas(mesh)
    labels = partition(mesh, m, partition_method, solve=solve)
    bumps = partition_of_unity(mesh, labels, width)
    base = np.ones(len(areas))
    if base_alpha:
        base = regularised_abs(gaussian_curvature(mesh), eps) ** base_alpha
    q = bumps.shape[1]
    return Family("hamiltonian", cotan_stiffness(mesh), areas, np.zeros((len(areas), 0)),
                  bumps, 4.0 * np.pi * k / areas.sum(), base, np.zeros(q),
                  np.full(q, gamma_max), tuple(f"gamma_{j}" for j in range(1, q + 1)),
                  {"m": q, "base_alpha": base_alpha, "n_params": q, "labels": labels})


def band_score(family: Family, theta: np.ndarray, phi: np.ndarray, x: np.ndarray, k: int,
               objective: str = "frobenius", band: int = 0) -> float:
    """Mean of :func:`exact_score` over the first k' columns of ``phi``, k' ∈ [k ± band]."""
    return float(np.mean([exact_score(family, theta, phi[:, :kk], x, objective)
                          for kk in range(k - band, k + band + 1)]))


def exact_score(family: Family, theta: np.ndarray, phi: np.ndarray, x: np.ndarray,
                objective: str = "frobenius") -> float:
    """Score of the first k eigenvectors ``phi`` (n, k) of θ: ``frobenius`` Σ|x − ΦΦᵀMx|²
    (L²), ``area`` Σ a|x − x̂|² with the area-optimal x̂ (L⁴)."""
    if objective == "frobenius":
        x_hat = phi @ (phi.T @ (family.mass(theta)[:, None] * x))
        return float(((x - x_hat) ** 2).sum())
    if objective == "area":
        weighted = family.areas[:, None] * phi
        x_hat = phi @ np.linalg.solve(phi.T @ weighted, weighted.T @ x)
        return float(family.areas @ ((x - x_hat) ** 2).sum(axis=1))
    raise ShapeRepError(f"objective must be one of {OBJECTIVES}, got {objective!r}")


class ReducedScore:
    """Score and exact gradient of the Rayleigh–Ritz problem in span U (n, p), p > k.

    ``u`` must have orthonormal columns (Euclidean); X = U X_U + R with R ⟂ U, X̂ = U Y, so
    the error is R + U(X_U − Y) and both objectives are evaluated in p-dimensional terms.
    ``band`` > 0 averages the score over k' ∈ [k − band, k + band] (see :func:`tune`).
    One evaluation costs two n·p² products (UᵀMU, the Ritz vectors), one p × p generalised
    eigh and O(n·p·k) per k' for the gradient.
    """

    def __init__(self, family: Family, u: np.ndarray, x: np.ndarray, k: int,
                 objective: str = "frobenius", band: int = 0):
        if objective not in OBJECTIVES:
            raise ShapeRepError(f"objective must be one of {OBJECTIVES}, got {objective!r}")
        if k - band < 1 or k + band >= u.shape[1]:
            raise ShapeRepError(f"need 1 ≤ k − band, k + band < p; got k = {k}, band = {band}, "
                                f"p = {u.shape[1]}")
        self.family, self.k, self.objective = family, k, objective
        self.ks = range(k - band, k + band + 1)
        self.u = np.asfortranarray(u)
        self.x = np.asarray(x, dtype=np.float64)
        a = family.areas
        self.ux = self.u.T @ self.x
        r = self.x - self.u @ self.ux
        self.rr = float((r * r).sum())
        self.rar = float(a @ (r * r).sum(axis=1))
        self.uar = self.u.T @ (a[:, None] * r)
        self.uau = self._gram(a)
        self.uax = self.u.T @ (a[:, None] * self.x)
        self.su = symmetric(self.u.T @ (family.stiffness @ self.u))
        self.evaluations = 0

    def _gram(self, d: np.ndarray) -> np.ndarray:
        return symmetric(self.u.T @ (d[:, None] * self.u))

    def __call__(self, theta: np.ndarray) -> tuple[float, np.ndarray]:
        """(score, gradient (q,)) of the reduced problem at θ, averaged over the band."""
        fam, u = self.family, self.u
        self.evaluations += 1
        mass = fam.mass(theta)
        has_v = fam.potentials.shape[1] > 0
        su = self.su + self._gram(fam.areas * fam.potential(theta)) if has_v else self.su
        lam, c_all = scipy.linalg.eigh(su, self._gram(mass), driver="gvd", check_finite=False)
        lift = u @ c_all  # (n, p): the Ritz vectors
        b = u.T @ (mass[:, None] * self.x) if self.objective == "frobenius" else None
        value, g_mass, g_stiff = 0.0, np.zeros(len(mass)), np.zeros(len(mass))
        for k in self.ks:
            c = c_all[:, :k]
            if b is not None:
                z = self.ux - c @ (c.T @ b)
                value += self.rr + float((z * z).sum())
                g_c = -2.0 * (z @ (b.T @ c) + b @ (z.T @ c))
                g_mass += ((u @ (-2.0 * c @ (c.T @ z))) * self.x).sum(axis=1)
            else:
                d = np.linalg.solve(c.T @ self.uau @ c, c.T @ self.uax)
                z = self.ux - c @ d
                value += (self.rar + 2.0 * float((z * self.uar).sum())
                          + float((z * (self.uau @ z)).sum()))
                g_c = -2.0 * (self.uax - self.uau @ (c @ d)) @ d.T
            h = c_all.T @ g_c  # (p, k)
            gap = lam[None, :k] - lam[k:, None]  # (p − k, k): pairs j > k ≥ i
            # a (numerically) degenerate pair across k: the score is not differentiable
            # there (any rotation inside the multiplet is a minimiser); its term is dropped
            tiny = np.abs(gap) <= 1e-10 * max(abs(lam[k - 1]), abs(lam[-1]), 1e-300)
            e = np.divide(h[k:], gap, out=np.zeros_like(gap), where=~tiny)
            phi, out = lift[:, :k], lift[:, k:]
            if fam.fields.shape[1]:
                g_mass -= ((out @ (e * lam[None, :k])) * phi).sum(axis=1)
                g_mass -= 0.5 * ((phi @ symmetric(h[:k])) * phi).sum(axis=1)
            if has_v:
                g_stiff += ((out @ e) * phi).sum(axis=1)
        count = len(self.ks)
        grad_c = fam.fields.T @ (2.0 * mass * g_mass) if fam.fields.shape[1] else np.zeros(0)
        grad_h = (fam.scale * (fam.potentials.T @ (fam.areas * g_stiff)) if has_v
                  else np.zeros(0))
        return value / count, np.concatenate([grad_c, grad_h]) / count


@dataclass
class TuneResult:
    """Outcome of :func:`tune`.

    theta : (q,) best exactly evaluated parameters; value : its exact objective.
    basis : the exact Eigenbasis at theta (anchor size); n_solves : full eigen solves;
    seconds : wall time; history : one dict per exact solve (θ, value, predicted, accepted).
    """

    theta: np.ndarray
    value: float
    basis: Eigenbasis
    n_solves: int
    seconds: float
    history: list[dict]
    n_params: int
    objective: str
    evaluations: int = 0


@blas_limited
def tune(family: Family, x: np.ndarray, k: int, *, objective: str = "frobenius",
         theta0: np.ndarray | None = None, anchor_k: int | None = None, max_solves: int = 12,
         radius: float = 0.25, max_radius: float = 2.0, inner_maxiter: int = 30,
         rtol: float = 2e-3, band: int = 0,
         solve: Callable = solve_eigenbasis,
         progress: Callable[[dict], None] | None = None) -> TuneResult:
    """Minimise the objective at k over the family's θ (bounds respected), trust region.

    Parameters
    ----------
    family : from :func:`tuned_conformal` or :func:`hamiltonian`.
    x : (n, 3) the signal (coordinates) the score is computed for.
    k : the truncation; anchor_k : pairs per exact solve, p (default min(2k, n − 2)).
    theta0 : start (default: the lower bound for γ, α = 0.5, β = 0).
    max_solves : cap on full eigen solves (the first anchor included).
    radius : initial box half-width in :meth:`Family.step_units` (grows ×2 on a good step
        that reaches the box, shrinks ×½ on a poor one, ×¼ on a rejected one).
    max_radius : cap on the box half-width.
    band : minimise the mean score over k' ∈ [k − band, k + band] instead of the score at k.
        Where λ_k and λ_{k+1} nearly cross the span of the first k eigenvectors turns fast and
        the score at k has steep, narrow steps on which L-BFGS-B stalls; averaging over a band
        of truncations divides each step by 2·band + 1. ``value`` is then the band mean;
        ``history`` records the score at k of every solve as well.
    rtol : stop when the model predicts less than this relative decrease inside a box that
        does not bind (a binding box is widened first, without a solve).
    """
    start = time.perf_counter()
    n = family.areas.shape[0]
    p = int(anchor_k or min(2 * k, n - 2))
    if theta0 is None:
        theta0 = np.where(np.array(family.names) == "alpha", 0.5, 0.0)
    theta = np.clip(np.asarray(theta0, dtype=np.float64), family.lower, family.upper)
    units = family.step_units()
    history: list[dict] = []
    evaluations = 0

    def exact(th: np.ndarray) -> tuple[Eigenbasis, float]:
        basis = solve(*family.operators(th), p)
        return basis, band_score(family, th, basis.eigenvectors, x, k, objective, band)

    def at_k(basis: Eigenbasis, th: np.ndarray) -> float:
        return exact_score(family, th, basis.eigenvectors[:, :k], x, objective)

    basis, value = exact(theta)
    history.append({"theta": theta.tolist(), "value": value, "at_k": at_k(basis, theta),
                    "predicted": None, "accepted": True, "radius": radius})
    if progress:
        progress(history[-1])
    rounds = 0
    while len(history) < max_solves and rounds < 3 * max_solves:
        rounds += 1
        u, _ = np.linalg.qr(basis.eigenvectors)
        model = ReducedScore(family, u, x, k, objective, band)
        lo = np.maximum(family.lower, theta - radius * units)
        hi = np.minimum(family.upper, theta + radius * units)

        def normalised(t: np.ndarray, model: ReducedScore = model, scale: float = value):
            f, g = model(t)
            return f / scale, g / scale

        found = minimize(normalised, theta, jac=True, method="L-BFGS-B",
                         bounds=list(zip(lo, hi, strict=True)),
                         options={"maxiter": inner_maxiter, "ftol": 1e-12, "gtol": 1e-10})
        evaluations += model.evaluations
        candidate = np.clip(found.x, family.lower, family.upper)
        at_box = bool(np.any((np.isclose(candidate, lo) & (lo > family.lower))
                             | (np.isclose(candidate, hi) & (hi < family.upper))))
        predicted = value * (1.0 - float(found.fun))
        if predicted <= rtol * value:
            if at_box and radius < max_radius:
                radius *= 2.0  # the box, not the model, stopped the step: widen, no solve
                continue
            break
        cand_basis, cand_value = exact(candidate)
        ratio = (value - cand_value) / predicted
        accepted = cand_value < value
        history.append({"theta": candidate.tolist(), "value": cand_value,
                        "at_k": at_k(cand_basis, candidate), "predicted": value - predicted,
                        "ratio": ratio, "accepted": accepted, "radius": radius})
        if progress:
            progress(history[-1])
        if accepted:
            theta, basis, value = candidate, cand_basis, cand_value
        radius = next_radius(radius, ratio, accepted, at_box, max_radius)
    return TuneResult(theta, value, basis, len(history), time.perf_counter() - start,
                      history, family.n_params, objective, evaluations)


def next_radius(radius: float, ratio: float, accepted: bool, at_box: bool,
                max_radius: float) -> float:
    """The trust region's next radius: doubled (to ``max_radius``) after a step that reached
    the region's edge and was predicted well (ratio > 0.75), halved after a poorly predicted
    accepted step (ratio < 0.25), quartered after a rejected one."""
    if not accepted:
        return radius * 0.25
    if ratio > 0.75 and at_box:
        return min(2.0 * radius, max_radius)
    return radius * 0.5 if ratio < 0.25 else radius

"""α search with few full eigensolves: Rayleigh–Ritz in the span of a few exact bases.

For ``interpolated`` the stiffness W is the same for every α and only the diagonal mass
M_α = diag(a_i w_i^α) changes, so the eigenbases at nearby α span nearly the same space. An
approximate sample at α is the Rayleigh–Ritz solution of (W, M_α) in a fixed orthonormal U
(n × p, the union of the two nearest exact bases), evaluated entirely in reduced coordinates
(:class:`ReducedModel`): everything that touches n rows except Uᵀ M_α U (one SYRK) and Uᵀ M_α X
is precomputed once per U, so a sample costs n·p² + O(p³) flops (a GEMM and a p × p
divide-and-conquer eigh) instead of a sparse solve. Exact bases are solved for k + a margin
(:func:`extended_k`) so U also holds the pairs just above the truncation index.

The search

1. solves exactly at α ∈ {0, ¼, ½, ¾, 1} (stage ``"grid"``): an exact bracket of the minimum;
2. evaluates the approximate error on a 21-point grid over [0, 1] and an 11-point grid inside
   the bracket, each α in the span of the two exact bases around it (stage ``"approx"``), and
   refines the approximate minimum with Brent's method;
3. solves exactly at that minimiser (stage ``"refine"``), re-approximates α ± 0.02 with the new
   exact basis and its neighbour, and moves to the new minimiser; it stops when that moves
   less than xtol/2 (at most ``MAX_REFINE`` times).

α* is the best *exactly evaluated* point, so its reported error is exact and never worse than
the exact coarse grid. Full solves: 5 + 1…``MAX_REFINE`` ≤ 8. Approximate samples are only for
the curve and for placing the exact refinements.

Note: near its minimum the exact MSE(α) is not smooth on the 0.01 scale (eigenvalues cross at
the truncation index k, so the k-th basis function jumps), and α* is only as well defined as
that curve (docs/performance.md).

General α methods: when the mass diagonal is log-affine in α (``interpolated``; checked at
α = ½ against the built operator) M_α is formed from M_0 and M_1 without rebuilding the
operator; otherwise the operator is rebuilt per sample. When the stiffness changes with α
(e.g. ``equi-affine``) Uᵀ S_α U is recomputed per sample; a non-diagonal mass is projected with
a sparse product.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

import numpy as np
import scipy.linalg
import scipy.sparse as sp
from scipy.optimize import minimize_scalar

import methods
from shaperep.alpha_search import AlphaSample, AlphaSearchResult
from shaperep.eigen import Eigenbasis, blas_threads, diagonal_of
from shaperep.mesh import Mesh
from shaperep.operators import voronoi_areas
from shaperep.projection import MEASURES, PROJECTIONS, check_choice

ANCHORS = (0.0, 0.25, 0.5, 0.75, 1.0)
APPROX_GRID = 21
BRACKET_GRID = 11
LOCAL = 0.02
LOCAL_STEP = 0.005
MAX_REFINE = 3
RR_ANCHORS = 2


def extended_k(k: int, n: int) -> int:
    """Pairs solved per exact basis: k plus a margin, so the subspace also holds the pairs
    just above the truncation index that cross it as α moves."""
    return int(min(k + max(10, k // 10), n - 2))


def worth_subspace(n_vertices: int, k: int) -> bool:
    """Whether the subspace search pays: not for dense-size problems or k close to n."""
    from shaperep.eigen import DENSE_LIMIT

    return n_vertices > DENSE_LIMIT and n_vertices > 4 * k


class ReducedModel:
    """Reconstruction error of the Rayleigh–Ritz basis in span U, in reduced coordinates.

    U (n, p) has orthonormal columns. With X = U X_U + R (R ⟂ U, Euclidean) and the
    reconstruction X̂ = U Y, the error is X − X̂ = R + U Z with Z = X_U − Y, so

    * area measure: Σ a_i |e_i|² = RᵀAR + 2 tr(Zᵀ UᵀAR) + tr(Zᵀ UᵀAU Z);
    * Euclidean (frobenius, sum-squared): ‖R‖² + ‖Z‖² (R ⟂ U);

    which avoids cancelling the O(|X|²) terms. Y per projection, with Φ = U C (C: p × k):
    ``metric`` C c with c = Cᵀ(Uᵀ M_α X); ``area-optimal`` C (CᵀUᵀAUC)⁻¹ CᵀUᵀAX;
    ``unit-columns`` C N⁻² Cᵀ UᵀX with N² = diag(CᵀC) (UᵀU = I).
    """

    def __init__(self, mesh: Mesh, u: np.ndarray, k: int, projection: str, measure: str,
                 stiffness: sp.spmatrix | None = None):
        check_choice("projection", projection, PROJECTIONS)
        check_choice("measure", measure, MEASURES)
        self.u = np.asfortranarray(u)
        self.k, self.projection, self.measure = k, projection, measure
        x = mesh.vertices
        a = voronoi_areas(mesh)
        self.x = x
        self.ux = self.u.T @ x
        r = x - self.u @ self.ux
        self.rr = float((r * r).sum())
        self.rar = float(a @ (r * r).sum(axis=1))
        self.uar = self.u.T @ (a[:, None] * r)
        self.uau = self._gram(a)
        self.uax = self.u.T @ (a[:, None] * x)
        centroid = a @ x / a.sum()
        self.spread = float(a @ ((x - centroid) ** 2).sum(axis=1))
        self.su = None if stiffness is None else self.project(stiffness)

    def _gram(self, diag: np.ndarray) -> np.ndarray:
        """Uᵀ diag(d) U (p × p) by one SYRK on (√d · U)."""
        g = self.u.T @ (diag[:, None] * self.u)  # GEMM: faster than SYRK + copy here
        return 0.5 * (g + g.T)

    def project(self, matrix: sp.spmatrix) -> np.ndarray:
        g = self.u.T @ (sp.csr_matrix(matrix) @ self.u)
        return 0.5 * (g + g.T)

    def ritz(self, mass: np.ndarray | sp.spmatrix, stiffness: sp.spmatrix | None = None):
        """Ritz values (k,) and coefficients C (p, k) of (S_α, M_α) in U; mass a diagonal (n,)
        or a sparse matrix."""
        su = self.su if stiffness is None else self.project(stiffness)
        mu = self._gram(mass) if isinstance(mass, np.ndarray) else self.project(mass)
        # all p pairs by divide and conquer is faster than the subset driver for p ≲ 2k
        lam, c = scipy.linalg.eigh(su, mu, driver="gvd", overwrite_a=stiffness is not None,
                                   overwrite_b=True, check_finite=False)
        return lam[:self.k], c[:, :self.k]

    def error(self, mass: np.ndarray | sp.spmatrix, stiffness: sp.spmatrix | None = None,
              ) -> float:
        _, c = self.ritz(mass, stiffness)
        if self.projection == "metric":
            if isinstance(mass, np.ndarray):
                umx = self.u.T @ (mass[:, None] * self.x)
            else:
                umx = self.u.T @ (mass @ self.x)
            y = c @ (c.T @ umx)
        elif self.projection == "area-optimal":
            gram = c.T @ (self.uau @ c)
            y = c @ np.linalg.solve(gram, c.T @ self.uax)
        else:
            norms2 = (c * c).sum(axis=0)
            y = (c / norms2) @ (c.T @ self.ux)
        z = self.ux - y
        if self.measure in ("area", "relative-area"):
            value = self.rar + 2.0 * float((z * self.uar).sum()) + float((z * (self.uau @ z)).sum())
            value = max(value, 0.0)
            return value / self.spread if self.measure == "relative-area" else value
        value = max(self.rr + float((z * z).sum()), 0.0)
        return float(np.sqrt(value)) if self.measure == "frobenius" else value


def search_alpha_subspace(
    mesh: Mesh,
    method_name: str,
    k: int,
    params: Mapping[str, Any] | None = None,
    *,
    projection: str = "metric",
    measure: str = "area",
    solver: str | None = None,
    xtol: float = 5e-3,
    progress: Callable[[AlphaSample], None] | None = None,
) -> AlphaSearchResult:
    """Minimise the k-term reconstruction error over α ∈ [0, 1] (see the module docstring)."""
    from threadpoolctl import threadpool_limits

    from shaperep.pipeline import build_basis, scores

    method = methods.get(method_name)
    params = dict(params or {})
    samples: list[AlphaSample] = []
    k_ext = extended_k(k, mesh.n_vertices)
    exact: dict[float, tuple[Eigenbasis, float]] = {}
    approx: dict[tuple, float] = {}

    def record(alpha: float, mse: float, stage: str) -> None:
        sample = AlphaSample(alpha, mse, stage)
        samples.append(sample)
        if progress is not None:
            progress(sample)

    def solve_exact(alpha: float, stage: str) -> float:
        alpha = round(float(alpha), 12)
        if alpha not in exact:
            basis = build_basis(mesh, method_name, k_ext, {**params, "alpha": alpha}, solver)
            mse = scores(mesh, basis, [k], projection, measure)[k]
            exact[alpha] = (basis, mse)
            record(alpha, mse, stage)
        return exact[alpha][1]

    def build(alpha: float):
        stiffness, mass = method.build(mesh, **method.resolve({**params, "alpha": alpha}))
        return sp.csr_matrix(stiffness), sp.csr_matrix(mass)

    s0, m0 = build(0.0)
    s1, m1 = build(1.0)
    fixed_stiffness = (s0 - s1).count_nonzero() == 0
    d0, d1 = diagonal_of(m0), diagonal_of(m1)
    log_affine = False
    if d0 is not None and d1 is not None and np.all(d0 > 0) and np.all(d1 > 0):
        d_half = diagonal_of(build(0.5)[1])
        log_affine = d_half is not None and np.allclose(d_half, np.sqrt(d0 * d1), rtol=1e-10,
                                                        atol=0)
    cache: dict[tuple[float, ...], ReducedModel] = {}

    def model(anchors: tuple[float, ...]) -> ReducedModel:
        if anchors not in cache:
            u = np.hstack([exact[a][0].eigenvectors for a in anchors])
            u, _ = np.linalg.qr(u)
            if len(cache) >= 3:
                cache.pop(next(iter(cache)))
            cache[anchors] = ReducedModel(mesh, u, k, projection, measure,
                                          s0 if fixed_stiffness else None)
        return cache[anchors]

    def operators_at(alpha: float):
        if log_affine:
            return d0 * (d1 / d0) ** alpha, None
        stiffness, mass = build(alpha)
        diag = diagonal_of(mass)
        return (mass if diag is None else diag), (None if fixed_stiffness else stiffness)

    def nearest(alpha: float, count: int = RR_ANCHORS) -> tuple[float, ...]:
        return tuple(sorted(sorted(exact, key=lambda a: (abs(a - alpha), a))[:count]))

    def evaluate_approx(alpha: float, anchors: tuple[float, ...] | None = None) -> float:
        alpha = round(float(min(max(alpha, 0.0), 1.0)), 12)
        if alpha in exact:
            return exact[alpha][1]
        key = (alpha, anchors or nearest(alpha))
        if key not in approx:
            approx[key] = model(key[1]).error(*operators_at(alpha))
            record(alpha, approx[key], "approx")
        return approx[key]

    def approx_minimum(grid: np.ndarray, anchors: tuple[float, ...] | None = None) -> float:
        values = [evaluate_approx(a, anchors) for a in grid]
        best = int(np.argmin(values))
        low, high = grid[max(best - 1, 0)], grid[min(best + 1, len(grid) - 1)]
        found = minimize_scalar(lambda a: evaluate_approx(a, anchors), bounds=(low, high),
                                method="bounded", options={"xatol": xtol / 5})
        candidates = [(float(found.fun), float(found.x)), (values[best], float(grid[best]))]
        return min(candidates)[1]

    def bracketing(alpha: float) -> tuple[float, ...]:
        """The exact α's just below and above ``alpha`` (their bases span the RR subspace)."""
        below = [a for a in exact if a <= alpha]
        above = [a for a in exact if a >= alpha]
        pair = {max(below) if below else min(above), min(above) if above else max(below)}
        return tuple(sorted(pair))

    with threadpool_limits(limits=blas_threads()):
        # 1. exact coarse grid: brackets the minimum with exact values
        for a in ANCHORS:
            solve_exact(a, "grid")
        best = min(ANCHORS, key=lambda a: exact[a][1])
        i = ANCHORS.index(best)
        low, high = ANCHORS[max(i - 1, 0)], ANCHORS[min(i + 1, len(ANCHORS) - 1)]
        # 2. the whole curve, approximately: each α in the span of the two exact bases around
        #    it (for the figure), finer inside the bracket, then Brent on the approximation
        for a in np.linspace(0.0, 1.0, APPROX_GRID):
            evaluate_approx(a, bracketing(a))
        grid = np.linspace(low, high, BRACKET_GRID)
        values = [evaluate_approx(a, bracketing(a)) for a in grid]
        j = int(np.argmin(values))
        found = minimize_scalar(lambda a: evaluate_approx(a, bracketing(a)),
                                bounds=(grid[max(j - 1, 0)], grid[min(j + 1, len(grid) - 1)]),
                                method="bounded", options={"xatol": xtol / 2})
        alpha = min([(float(found.fun), float(found.x)), (values[j], float(grid[j]))])[1]
        # 3. exact solves at the approximate minimiser, re-approximated around each new exact
        #    basis with its nearest neighbour, until the minimiser stops moving
        for _ in range(MAX_REFINE):
            solve_exact(alpha, "refine")
            centre = round(float(alpha), 12)
            local = centre + np.arange(-LOCAL, LOCAL + 1e-12, LOCAL_STEP)
            local = local[(local >= 0.0) & (local <= 1.0)]
            values = [evaluate_approx(a, bracketing(a)) for a in local]
            new = round(float(local[int(np.argmin(values))]), 12)
            if abs(new - centre) <= xtol / 2 or new in exact:
                break
            alpha = new
    winner = min(exact.items(), key=lambda item: item[1][1])
    return AlphaSearchResult(winner[0], winner[1][1], tuple(samples), "subspace")

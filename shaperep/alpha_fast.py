"""α search with few full eigensolves: Rayleigh–Ritz in the span of a few exact bases.

For ``interpolated`` the stiffness is the same for every α and only the diagonal mass changes,
so the eigenbases at nearby α span nearly the same space. The search therefore

1. solves exactly at α ∈ {0, ½, 1} (stage ``"grid"``, exact error);
2. evaluates the error on an 11-point grid and refines it with Brent's method using
   *approximate* bases: the Rayleigh–Ritz pairs of (S_α, M_α) in U = span of the two nearest
   exact bases (dimension ≤ 2k; UᵀSU is computed once when S does not depend on α) — these
   samples are marked stage ``"approx"`` and are only for the curve and the bracket;
3. solves exactly at the approximate minimiser (stage ``"refine"``), adds that basis to the
   anchors and re-minimises the approximate error near it; it stops when the approximate
   minimiser moves less than xtol/2 from the last exact point (at most ``MAX_REFINE`` times).

Note: near its minimum the exact MSE(α) is not smooth on the 0.01 scale (eigenvalues cross
at the truncation index k), so α* is only as well defined as that curve (docs/performance.md).

α* is an exactly evaluated point, so its reported error is exact. Full solves: 3 + 1…3 ≤ 6.
Works for any α method (the stiffness is projected per α when it changes with α).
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
from shaperep.eigen import Eigenbasis, blas_threads
from shaperep.mesh import Mesh

ANCHORS = (0.0, 0.5, 1.0)
APPROX_GRID = 11
MAX_REFINE = 3
RR_ANCHORS = 2
LOCAL = 0.05


def worth_subspace(n_vertices: int, k: int) -> bool:
    """Whether the subspace search pays: not for dense-size problems or k close to n."""
    from shaperep.eigen import DENSE_LIMIT

    return n_vertices > DENSE_LIMIT and n_vertices > 4 * k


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
    exact: dict[float, tuple[Eigenbasis, float]] = {}
    approx: dict[float, float] = {}

    def record(alpha: float, mse: float, stage: str) -> None:
        sample = AlphaSample(alpha, mse, stage)
        samples.append(sample)
        if progress is not None:
            progress(sample)

    def solve_exact(alpha: float, stage: str) -> float:
        alpha = round(float(alpha), 12)
        if alpha not in exact:
            basis = build_basis(mesh, method_name, k, {**params, "alpha": alpha}, solver)
            mse = scores(mesh, basis, [k], projection, measure)[k]
            exact[alpha] = (basis, mse)
            record(alpha, mse, stage)
        return exact[alpha][1]

    def operators(alpha: float):
        stiffness, mass = method.build(mesh, **method.resolve({**params, "alpha": alpha}))
        return sp.csr_matrix(stiffness), sp.csr_matrix(mass)

    s0, _ = operators(0.0)
    s1, _ = operators(1.0)
    fixed_stiffness = (s0 - s1).count_nonzero() == 0
    cache: dict[tuple[float, ...], tuple[np.ndarray, np.ndarray | None]] = {}

    def subspace(anchors: tuple[float, ...]):
        if anchors not in cache:
            u = np.hstack([exact[a][0].eigenvectors for a in anchors])
            u, _ = np.linalg.qr(u)
            cache.clear()
            cache[anchors] = (u, u.T @ (s0 @ u) if fixed_stiffness else None)
        return cache[anchors]

    def rr_mse(alpha: float, anchors: tuple[float, ...]) -> float:
        u, su = subspace(anchors)
        stiffness, mass = operators(alpha)
        if su is None:
            su = u.T @ (stiffness @ u)
        mu = u.T @ (mass @ u)
        lam, y = scipy.linalg.eigh(0.5 * (su + su.T), 0.5 * (mu + mu.T),
                                   subset_by_index=[0, k - 1])
        basis = Eigenbasis(lam, u @ y, mass, float("nan"), "rayleigh-ritz")
        return scores(mesh, basis, [k], projection, measure)[k]

    def nearest(alpha: float, count: int = RR_ANCHORS) -> tuple[float, ...]:
        return tuple(sorted(sorted(exact, key=lambda a: (abs(a - alpha), a))[:count]))

    def evaluate_approx(alpha: float) -> float:
        alpha = round(float(min(max(alpha, 0.0), 1.0)), 12)
        if alpha in exact:
            return exact[alpha][1]
        key = (alpha, nearest(alpha))
        if key not in approx:
            approx[key] = rr_mse(alpha, key[1])
            record(alpha, approx[key], "approx")
        return approx[key]

    def approx_minimum(low: float, high: float) -> float:
        low, high = max(low, 0.0), min(high, 1.0)
        found = minimize_scalar(evaluate_approx, bounds=(low, high), method="bounded",
                                options={"xatol": xtol / 5})
        candidates = [(float(found.fun), float(found.x))]
        candidates += [(m, a) for a, (_, m) in exact.items() if low <= a <= high]
        return min(candidates)[1]

    with threadpool_limits(limits=blas_threads()):
        for a in ANCHORS:
            solve_exact(a, "grid")
        grid = np.linspace(0.0, 1.0, APPROX_GRID)
        values = [evaluate_approx(a) for a in grid]
        best = int(np.argmin(values))
        alpha = approx_minimum(grid[max(best - 1, 0)], grid[min(best + 1, len(grid) - 1)])
        for _ in range(MAX_REFINE):
            solve_exact(alpha, "refine")
            new = approx_minimum(alpha - LOCAL, alpha + LOCAL)
            if abs(new - alpha) <= xtol / 2:
                break
            alpha = new
    winner = min(exact.items(), key=lambda item: item[1][1])
    return AlphaSearchResult(winner[0], winner[1][1], tuple(samples))

"""Bounded scalar search for the α ∈ [0, 1] that minimises the reconstruction error.

A coarse grid brackets the minimum, then Brent's bounded method (``scipy.optimize.
minimize_scalar``) refines it inside the bracket to ``xtol``. Every evaluation is kept, so the
workflow can draw the error-vs-α curve from the samples.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.optimize import minimize_scalar

DEFAULT_GRID = 6
DEFAULT_XTOL = 5e-3


@dataclass(frozen=True)
class AlphaSample:
    alpha: float
    mse: float
    stage: str  # "grid" or "refine"


@dataclass(frozen=True)
class AlphaSearchResult:
    """α*, its error, every (α, error) pair evaluated (in order), and the search used."""

    alpha: float
    mse: float
    samples: tuple[AlphaSample, ...]
    engine: str = "exact"

    @property
    def n_evaluations(self) -> int:
        return len(self.samples)


def search_alpha(
    evaluate: Callable[[float], float],
    *,
    bounds: tuple[float, float] = (0.0, 1.0),
    grid: int = DEFAULT_GRID,
    xtol: float = DEFAULT_XTOL,
    progress: Callable[[AlphaSample], None] | None = None,
) -> AlphaSearchResult:
    """Minimise ``evaluate(α)`` over ``bounds``: ``grid`` equispaced points, then Brent.

    The refinement runs inside [α_{i−1}, α_{i+1}] around the best grid point α_i and stops
    when the bracket is below ``xtol``; the best of all samples is returned.
    """
    low, high = bounds
    samples: list[AlphaSample] = []
    memo: dict[float, float] = {}

    def run(alpha: float, stage: str) -> float:
        key = round(float(alpha), 12)
        if key not in memo:
            memo[key] = float(evaluate(key))
            sample = AlphaSample(key, memo[key], stage)
            samples.append(sample)
            if progress is not None:
                progress(sample)
        return memo[key]

    alphas = np.linspace(low, high, max(grid, 3))
    values = [run(a, "grid") for a in alphas]
    best = int(np.argmin(values))
    bracket = (alphas[max(best - 1, 0)], alphas[min(best + 1, len(alphas) - 1)])
    minimize_scalar(lambda a: run(a, "refine"), bounds=bracket, method="bounded",
                    options={"xatol": xtol})
    winner = min(samples, key=lambda s: s.mse)
    return AlphaSearchResult(winner.alpha, winner.mse, tuple(samples))

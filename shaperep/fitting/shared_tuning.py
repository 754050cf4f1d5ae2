"""Parameters shared across shapes, tuned on a training set: the trust region of
:func:`shaperep.fitting.tuning.tune`, with the per-shape reduced models of
:class:`~shaperep.fitting.tuning.ReducedScore` summed into one objective.

Each training shape s has a :class:`~shaperep.fitting.tuning.Family` (the same parameter
vector θ for every shape: e.g. weights of local features in a conformal factor), its signal X_s,
its truncation k_s and a reference score r_s (the LBO's at k_s). The objective is the mean
log-ratio J(θ) = (1/S) Σ_s log(score_s(θ) / r_s) (0: as good as the LBO on average; each
shape counts the same whatever its size). A round anchors every shape at θ (one exact solve of
p_s = k_s + max(20, k_s/2) pairs each), minimises the sum of the reduced log-ratios with
L-BFGS-B in a box around θ, solves every shape exactly at the candidate and accepts it when
the exact J decreases (the box grows or shrinks as in ``tune``).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import minimize

from shaperep.fitting.tuning import Family, ReducedScore, exact_score, next_radius
from shaperep.spectral.eigen import solve_eigenbasis


@dataclass(frozen=True)
class TrainingShape:
    """One training shape: its family, signal (n, 3), truncation k and reference score."""

    name: str
    family: Family
    x: np.ndarray
    k: int
    reference: float

    @property
    def anchor_k(self) -> int:
        return min(self.k + max(20, self.k // 2), self.family.areas.shape[0] - 2)


@dataclass
class SharedResult:
    """θ, its exact mean log-ratio, per-shape log-ratios, the rounds' history, exact solves."""

    theta: np.ndarray
    value: float
    per_shape: dict[str, float]
    history: list[dict] = field(default_factory=list)
    solves: int = 0
    seconds: float = 0.0


def tune_shared(shapes: Sequence[TrainingShape], theta0: np.ndarray, lower: np.ndarray,
                upper: np.ndarray, *, objective: str = "area", radius: float = 0.25,
                max_radius: float = 1.0, max_rounds: int = 4, inner_maxiter: int = 25,
                rtol: float = 1e-3, solve: Callable = solve_eigenbasis,
                progress: Callable[[str], None] | None = None,
                checkpoint: Callable[[SharedResult], None] | None = None) -> SharedResult:
    """Minimise the mean log-ratio over ``shapes`` of the shared θ within [lower, upper].

    ``checkpoint``, when given, receives the result so far after every accepted round (so a
    run stopped for time keeps its last accepted θ)."""
    start = time.perf_counter()
    say = progress or (lambda text: None)
    solves = [0]

    def exact(theta: np.ndarray) -> tuple[float, dict[str, float], list[np.ndarray]]:
        ratios, anchors = {}, []
        for s in shapes:
            basis = solve(*s.family.operators(theta), s.anchor_k)
            solves[0] += 1
            score = exact_score(s.family, theta, basis.eigenvectors[:, :s.k], s.x, objective)
            ratios[s.name] = float(np.log(score / s.reference))
            anchors.append(basis.eigenvectors)
        return float(np.mean(list(ratios.values()))), ratios, anchors

    theta = np.clip(np.asarray(theta0, dtype=np.float64), lower, upper)
    value, ratios, anchors = exact(theta)
    history = [{"theta": theta.tolist(), "value": value, "accepted": True}]
    say(f"start: mean log-ratio {value:+.4f} at θ = {np.round(theta, 4).tolist()}")
    references = np.array([s.reference for s in shapes])
    for _round in range(max_rounds):
        models = [ReducedScore(s.family, np.linalg.qr(u)[0], s.x, s.k, objective)
                  for s, u in zip(shapes, anchors, strict=True)]

        def reduced(t: np.ndarray, models=models) -> tuple[float, np.ndarray]:
            total, grad = 0.0, np.zeros_like(t)
            for model, ref in zip(models, references, strict=True):
                f, g = model(t)
                total += np.log(f / ref)
                grad += g / f
            return total / len(models), grad / len(models)

        lo, hi = np.maximum(lower, theta - radius), np.minimum(upper, theta + radius)
        found = minimize(reduced, theta, jac=True, method="L-BFGS-B",
                         bounds=list(zip(lo, hi, strict=True)),
                         options={"maxiter": inner_maxiter, "ftol": 1e-12, "gtol": 1e-9})
        candidate = np.clip(found.x, lower, upper)
        predicted = value - float(found.fun)
        at_box = bool(np.any((np.isclose(candidate, lo) & (lo > lower))
                             | (np.isclose(candidate, hi) & (hi < upper))))
        if predicted <= rtol:
            if at_box and radius < max_radius:
                radius *= 2.0
                continue
            break
        cand_value, cand_ratios, cand_anchors = exact(candidate)
        accepted = cand_value < value
        ratio = (value - cand_value) / predicted
        history.append({"theta": candidate.tolist(), "value": cand_value,
                        "predicted": value - predicted, "accepted": accepted,
                        "radius": radius})
        say(f"round {_round + 1}: exact {cand_value:+.4f} (model {value - predicted:+.4f}), "
            f"{'accepted' if accepted else 'rejected'}, θ = {np.round(candidate, 4).tolist()}")
        if accepted:
            theta, value, ratios, anchors = candidate, cand_value, cand_ratios, cand_anchors
            if checkpoint is not None:
                checkpoint(SharedResult(theta, value, ratios, list(history), solves[0],
                                        time.perf_counter() - start))
        radius = next_radius(radius, ratio, accepted, at_box, max_radius)
    return SharedResult(theta, value, ratios, history, solves[0], time.perf_counter() - start)

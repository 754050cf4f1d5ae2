"""High-level steps shared by the CLI and the workflow: basis, scores, α search.

Everything here composes the core modules; no numerics of its own.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable, Mapping
from dataclasses import asdict, dataclass, field
from typing import Any

import methods
from shaperep.alpha_search import (
    DEFAULT_GRID,
    DEFAULT_XTOL,
    AlphaSample,
    AlphaSearchResult,
    search_alpha,
)
from shaperep.conventions import get_conventions
from shaperep.eigen import Eigenbasis, solve_eigenbasis
from shaperep.errors import MethodError
from shaperep.mesh import Mesh
from shaperep.projection import MEASURES, PROJECTIONS, Projector, check_choice


def resolve_params(method_name: str, params: Mapping[str, Any] | None = None,
                   conventions: str = "principled") -> dict[str, Any]:
    """Method parameters: convention defaults, overridden by explicit ``params``, validated."""
    method = methods.get(method_name)
    declared = {p.name for p in method.parameters}
    merged = get_conventions(conventions).params_for(method_name, declared)
    merged.update(params or {})
    return method.resolve(merged)


def build_basis(mesh: Mesh, method_name: str, k: int, params: Mapping[str, Any] | None = None,
                solver: str | None = None) -> Eigenbasis:
    """Eigenbasis of size k of ``method_name`` on ``mesh`` with fully resolved ``params``."""
    method = methods.get(method_name)
    resolved = method.resolve(params)
    stiffness, mass = method.build(mesh, **resolved)
    basis = solve_eigenbasis(stiffness, mass, k, solver)
    info = {"mesh": mesh.name, "n_vertices": mesh.n_vertices, "method": method_name,
            "params": resolved}
    return Eigenbasis(basis.eigenvalues, basis.eigenvectors, basis.mass, basis.residual,
                      basis.solver, basis.seconds, info)


def scores(mesh: Mesh, basis: Eigenbasis, ks: Iterable[int], projection: str,
           measure: str) -> dict[int, float]:
    """Error of the k-term reconstruction for every k in ``ks`` from one basis."""
    check_choice("measure", measure, MEASURES)
    projector = Projector(mesh, basis, projection)
    return {int(k): projector.error(int(k), measure) for k in ks}


def find_alpha(
    mesh: Mesh,
    method_name: str,
    k: int,
    params: Mapping[str, Any] | None = None,
    *,
    projection: str = "metric",
    measure: str = "area",
    solver: str | None = None,
    grid: int = DEFAULT_GRID,
    xtol: float = DEFAULT_XTOL,
    progress: Callable[[AlphaSample], None] | None = None,
) -> AlphaSearchResult:
    """The α search used by the CLI and the workflow: α* minimising the error at k.

    Where it pays (:func:`shaperep.alpha_fast.worth_subspace`) the subspace search (≤ 8 exact
    solves, the curve between them from Rayleigh–Ritz samples, stage ``approx``); on small
    problems every sample is an exact solve (``grid`` points, then Brent). Either way α* is
    the best exactly evaluated α.
    """
    from shaperep.alpha_fast import search_alpha_subspace, worth_subspace

    params = dict(params or {})
    if worth_subspace(mesh.n_vertices, k):
        return search_alpha_subspace(mesh, method_name, k, params, projection=projection,
                                     measure=measure, solver=solver, xtol=xtol,
                                     progress=progress)

    def evaluate(a: float) -> float:
        basis = build_basis(mesh, method_name, k, {**params, "alpha": a}, solver)
        return scores(mesh, basis, [k], projection, measure)[k]

    return search_alpha(evaluate, grid=grid, xtol=xtol, progress=progress)


@dataclass
class MseResult:
    """One (mesh, method, α, k, projection, measure) score, with provenance."""

    mesh: str
    n_vertices: int
    method: str
    k: int
    alpha: float | None
    projection: str
    measure: str
    mse: float
    seconds: float
    residual: float
    params: dict[str, Any] = field(default_factory=dict)
    alpha_samples: list[dict[str, Any]] = field(default_factory=list)

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)


def run_mse(
    mesh: Mesh,
    method_name: str,
    k: int,
    *,
    alpha: float | str | None = None,
    params: Mapping[str, Any] | None = None,
    projection: str = "metric",
    measure: str = "area",
    solver: str | None = None,
    progress: Callable[[AlphaSample], None] | None = None,
) -> MseResult:
    """Score one method; ``alpha="auto"`` searches α ∈ [0, 1] for the minimum of ``measure``."""
    check_choice("projection", projection, PROJECTIONS)
    check_choice("measure", measure, MEASURES)
    method = methods.get(method_name)
    params = dict(params or {})
    if alpha is not None and not method.has_alpha:
        raise MethodError(f"method {method_name!r} has no α parameter")
    start = time.perf_counter()
    samples: list[dict[str, Any]] = []
    if alpha == "auto":
        found = find_alpha(mesh, method_name, k, params, projection=projection,
                           measure=measure, solver=solver, progress=progress)
        samples = [asdict(s) for s in found.samples]
        params["alpha"] = found.alpha
    elif alpha is not None:
        params["alpha"] = alpha
    resolved = method.resolve(params)
    basis = build_basis(mesh, method_name, k, resolved, solver)
    value = scores(mesh, basis, [k], projection, measure)[k]
    return MseResult(mesh.name, mesh.n_vertices, method_name, k, resolved.get("alpha"),
                     projection, measure, value, time.perf_counter() - start, basis.residual,
                     resolved, samples)

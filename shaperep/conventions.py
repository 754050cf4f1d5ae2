"""Named bundles of choices: ``principled`` (the defaults) and ``paper`` (matches the paper).

A convention fixes, at once, the error measure, the projection, the graph-Laplacian variant,
hole closing and the curvature settings. Explicit options given by the user override it.
See ``docs/reproduction.md`` for how the ``paper`` bundle was established.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from shaperep.errors import ShapeRepError


@dataclass(frozen=True)
class Conventions:
    """Choices applied together; ``graph_*`` apply to the ``graph-laplacian`` method only."""

    name: str
    description: str
    measure: str
    projection: str
    graph_variant: str
    graph_projection: str
    close_holes: bool
    curvature: dict[str, Any]

    def projection_for(self, method: str) -> str:
        return self.graph_projection if method == "graph-laplacian" else self.projection

    def params_for(self, method: str, declared: set[str]) -> dict[str, Any]:
        """Parameter defaults this convention sets for ``method`` (only those it declares)."""
        params: dict[str, Any] = {}
        if method == "graph-laplacian":
            params["variant"] = self.graph_variant
        params.update({k: v for k, v in self.curvature.items() if k in declared})
        return {k: v for k, v in params.items() if k in declared}

    def as_dict(self) -> dict[str, Any]:
        return {"name": self.name, "measure": self.measure, "projection": self.projection,
                "graph_variant": self.graph_variant, "graph_projection": self.graph_projection,
                "close_holes": self.close_holes, **self.curvature}


CONVENTIONS: dict[str, Conventions] = {
    "principled": Conventions(
        name="principled",
        description="∫|S−Ŝ|² da in the original area, orthogonal projections, mesh as given",
        measure="area",
        projection="metric",
        graph_variant="combinatorial",
        graph_projection="metric",
        close_holes=False,
        curvature={"estimator": "angle-defect", "eps": 1e-2},
    ),
    "paper": Conventions(
        name="paper",
        description="Aflalo & Kimmel 2012 as printed: ‖X−X̂‖_F, random-walk graph Laplacian "
                    "with unit columns, closed holes",
        measure="frobenius",
        projection="metric",
        graph_variant="random-walk",
        graph_projection="unit-columns",
        close_holes=True,
        curvature={"estimator": "angle-defect", "eps": 1e-2},
    ),
}
DEFAULT_CONVENTIONS = "principled"


def get_conventions(name: str) -> Conventions:
    if name not in CONVENTIONS:
        raise ShapeRepError(f"unknown conventions {name!r}; choose one of {', '.join(CONVENTIONS)}")
    return CONVENTIONS[name]

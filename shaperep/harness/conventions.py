"""Named bundles of choices: ``principled`` (the defaults) and ``paper`` (matches the paper).

A bundle fixes, at once, the error measure, the projection and hole closing; a method may add
its own defaults under a bundle (:attr:`shaperep.method.Method.conventions`, e.g. the graph
Laplacian's random-walk variant and unit-column projection under ``paper``). Options the user
gives explicitly override the bundle. The bundle is resolved once, when a
:class:`~shaperep.harness.request.RunRequest` is built. ``docs/reproduction.md`` says how the
``paper`` bundle was established.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from shaperep.errors import ShapeRepError
from shaperep.method import Method


@dataclass(frozen=True)
class Conventions:
    """Choices applied together (``measure``, ``projection``, ``close_holes``)."""

    name: str
    description: str
    measure: str
    projection: str
    close_holes: bool

    def projection_for(self, method: Method) -> str:
        """The bundle's projection, or the one ``method`` declares for this bundle."""
        return method.convention_defaults(self.name).projection or self.projection

    def params_for(self, method: Method) -> dict[str, Any]:
        """Parameter defaults ``method`` declares for this bundle."""
        return dict(method.convention_defaults(self.name).params)

    def as_dict(self) -> dict[str, Any]:
        return {"name": self.name, "measure": self.measure, "projection": self.projection,
                "close_holes": self.close_holes}


CONVENTIONS: dict[str, Conventions] = {
    "principled": Conventions(
        name="principled",
        description="∫|S−Ŝ|² da in the original area, orthogonal projections, mesh as given",
        measure="area",
        projection="metric",
        close_holes=False,
    ),
    "paper": Conventions(
        name="paper",
        description="Aflalo & Kimmel 2012 as printed: ‖X−X̂‖_F, closed holes (and each "
                    "method's paper defaults: the random-walk graph Laplacian with unit "
                    "columns)",
        measure="frobenius",
        projection="metric",
        close_holes=True,
    ),
}
DEFAULT_CONVENTIONS = "principled"


def get_conventions(name: str) -> Conventions:
    if name not in CONVENTIONS:
        raise ShapeRepError(f"unknown conventions {name!r}; choose one of {', '.join(CONVENTIONS)}")
    return CONVENTIONS[name]

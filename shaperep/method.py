"""The plug-in contract for a metric: a :class:`Method` with declared :class:`Parameter` s.

A method turns a mesh (and its parameters, e.g. α) into a ``(stiffness, mass)`` pair of sparse
(n, n) matrices, stiffness symmetric PSD and mass SPD (see :mod:`shaperep.operators` for the
sign convention). Methods live one per file in the top-level ``methods`` package, each module
defining ``METHOD = Method(...)``; ``methods.registry()`` discovers them.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import scipy.sparse as sp

from shaperep.errors import MethodError
from shaperep.mesh import Mesh

OperatorFn = Callable[..., tuple[sp.spmatrix, sp.spmatrix]]


@dataclass(frozen=True)
class Parameter:
    """A method parameter: numeric with a [low, high] range, or a string with ``choices``."""

    name: str
    default: float | int | str
    description: str
    low: float | None = None
    high: float | None = None
    choices: tuple[str, ...] | None = None

    def coerce(self, value: Any) -> float | int | str:
        """Validate ``value`` (strings from the CLI are converted) or raise MethodError."""
        if self.choices is not None:
            text = str(value)
            if text not in self.choices:
                raise MethodError(f"{self.name} must be one of {', '.join(self.choices)}, "
                                  f"got {text!r}")
            return text
        try:
            number = int(value) if isinstance(self.default, int) else float(value)
        except (TypeError, ValueError):
            raise MethodError(f"{self.name} must be a number, got {value!r}") from None
        if number != number:  # NaN
            raise MethodError(f"{self.name} must be a number, got NaN")
        if (self.low is not None and number < self.low) or (
                self.high is not None and number > self.high):
            raise MethodError(f"{self.name} = {number} is outside [{self.low}, {self.high}]")
        return number

    def as_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {"name": self.name, "default": self.default,
                               "description": self.description}
        if self.choices is not None:
            out["choices"] = list(self.choices)
        else:
            out["range"] = [self.low, self.high]
        return out


@dataclass(frozen=True)
class Method:
    """A metric plug-in.

    Attributes
    ----------
    name : registry key, e.g. ``"lbo"`` (lower-case, dashes).
    description : one line for ``shaperep methods``.
    operator : ``operator(mesh, **params) -> (stiffness, mass)``.
    parameters : declared parameters; a numeric one named ``alpha`` in [0, 1] makes the method
        searchable by :mod:`shaperep.alpha_search`.
    """

    name: str
    description: str
    operator: OperatorFn
    parameters: tuple[Parameter, ...] = field(default=())

    @property
    def has_alpha(self) -> bool:
        return any(p.name == "alpha" for p in self.parameters)

    def resolve(self, params: Mapping[str, Any] | None = None) -> dict[str, Any]:
        """Defaults filled in, every value validated; unknown names are an error."""
        params = dict(params or {})
        known = {p.name: p for p in self.parameters}
        unknown = sorted(set(params) - set(known))
        if unknown:
            raise MethodError(f"method {self.name!r} has no parameter {unknown[0]!r} "
                              f"(parameters: {', '.join(known) or 'none'})")
        return {name: p.coerce(params.get(name, p.default)) for name, p in known.items()}

    def build(self, mesh: Mesh, **params: Any) -> tuple[sp.csr_matrix, sp.csr_matrix]:
        """Validated parameters → (stiffness, mass) as CSR matrices."""
        stiffness, mass = self.operator(mesh, **self.resolve(params))
        return sp.csr_matrix(stiffness), sp.csr_matrix(mass)

    def as_dict(self) -> dict[str, Any]:
        return {"name": self.name, "description": self.description,
                "parameters": [p.as_dict() for p in self.parameters]}


ALPHA = Parameter("alpha", 0.5, "interpolation exponent: 0 is the regular metric", 0.0, 1.0)
EPS = Parameter("eps", 1e-2, "curvature regularisation, as a fraction of the median", 0.0, 10.0)
RADIUS = Parameter("radius", 3, "quadric-fit ring radius (in mean edge lengths)", 1, 10)

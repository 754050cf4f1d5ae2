"""The declarations of a metric plug-in: a :class:`Method` with declared :class:`Parameter` s
and :class:`Property` s. Plug-ins import them from :mod:`shaperep.plugin` (with the building
blocks): ``from shaperep.plugin import Method, Parameter``.

**Sign convention (the only one in the package).** ``operator(mesh, **params)`` returns
``(stiffness, mass)``, two sparse (n, n) matrices: ``stiffness`` symmetric positive
semidefinite (libigl's ``cotmatrix`` is negative semidefinite, so the cotangent stiffness is
``-cotmatrix``), ``mass`` symmetric positive definite. A basis solves
``stiffness @ φ = λ · mass @ φ`` with eigenvalues λ ≥ 0 ascending and Φᵀ M Φ = I.

The mesh an operator receives has ``.vertices`` (n, 3) float64 and ``.faces`` (m, 3) int64,
0-based, consistently oriented; both arrays are read-only.

A method declares everything the harness needs to know about it: its parameters (validated
here), a display label and colour (figures), defaults per convention bundle (e.g. the graph
Laplacian's variant and projection under ``paper``), the parameters of one representative
instance (``example``: the regression table uses it) and the mathematical properties that the
contract tests check (:class:`Property`).
"""

from __future__ import annotations

import hashlib
import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

from shaperep.errors import MethodError

OperatorFn = Callable[..., tuple[Any, Any]]
NAME_PATTERN = re.compile(r"^[a-z][a-z0-9-]*$")

#: Matplotlib colours a method without a declared colour gets, chosen by a hash of its name.
FALLBACK_COLOURS = ("tab:brown", "tab:pink", "tab:olive", "tab:cyan", "darkgoldenrod",
                    "teal", "slateblue", "crimson")


def fallback_colour(name: str) -> str:
    """A colour of :data:`FALLBACK_COLOURS` chosen by a hash of ``name`` (stable across runs)."""
    return FALLBACK_COLOURS[hashlib.sha256(name.encode()).digest()[0] % len(FALLBACK_COLOURS)]


@dataclass(frozen=True)
class Parameter:
    """A method parameter: numeric with a [low, high] range, or a string with ``choices``.

    An integer ``default`` makes the parameter integer-valued.
    """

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
        if isinstance(value, bool):
            raise MethodError(f"{self.name} must be a number, got {value!r}")
        try:
            number = float(value)
        except (TypeError, ValueError):
            raise MethodError(f"{self.name} must be a number, got {value!r}") from None
        if number != number or number in (float("inf"), float("-inf")):
            raise MethodError(f"{self.name} must be a finite number, got {value!r}")
        if isinstance(self.default, int):
            if number != int(number):
                raise MethodError(f"{self.name} must be an integer, got {value!r}")
            number = int(number)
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


#: Property kinds and what the contract tests check for each (tests/test_contracts.py).
PROPERTY_KINDS = {
    "equals": "the operator equals another method's (at its defaults) at these parameters",
    "scale-invariant": "scaling the mesh by β leaves the eigenvalues unchanged",
    "intrinsic": "an isometric deformation (same edge lengths) leaves the operator unchanged",
    "affine-invariant": "a volume-preserving affine map leaves the spectrum unchanged, up to "
                        "the discretisation error of the curvature estimate",
}


@dataclass(frozen=True)
class Property:
    """A mathematical fact about a method, checked by the contract tests.

    ``kind`` is a key of :data:`PROPERTY_KINDS`; ``at`` the parameters where it holds
    (``(("alpha", 1.0),)``: at α = 1); ``other`` the method an ``equals`` property names.
    Build them with :func:`equals`, :func:`scale_invariant`, :func:`intrinsic` and
    :func:`affine_invariant`.
    """

    kind: str
    at: tuple[tuple[str, Any], ...] = ()
    other: str | None = None

    def __post_init__(self) -> None:
        if self.kind not in PROPERTY_KINDS:
            raise MethodError(f"unknown property kind {self.kind!r}; known: "
                              f"{', '.join(PROPERTY_KINDS)}")
        if (self.kind == "equals") != (self.other is not None):
            raise MethodError("an 'equals' property (and only it) names another method")

    @property
    def params(self) -> dict[str, Any]:
        return dict(self.at)

    def describe(self) -> str:
        where = ", ".join(f"{k} = {v:g}" if isinstance(v, float) else f"{k} = {v}"
                          for k, v in self.at)
        text = f"equals {self.other}" if self.kind == "equals" else self.kind
        return f"{text} at {where}" if where else text


def equals(other: str, **at: Any) -> Property:
    """The operator equals ``other``'s at the parameters ``at``: ``equals("lbo", alpha=0.0)``."""
    return Property("equals", tuple(sorted(at.items())), other)


def scale_invariant(**at: Any) -> Property:
    """Scaling the mesh leaves the eigenvalues unchanged (at the parameters ``at``)."""
    return Property("scale-invariant", tuple(sorted(at.items())))


def intrinsic(**at: Any) -> Property:
    """The operator depends on edge lengths only (at the parameters ``at``)."""
    return Property("intrinsic", tuple(sorted(at.items())))


def affine_invariant(**at: Any) -> Property:
    """Volume-preserving affine maps leave the spectrum unchanged (at the parameters ``at``)."""
    return Property("affine-invariant", tuple(sorted(at.items())))


@dataclass(frozen=True)
class Defaults:
    """What one convention bundle changes for a method: parameter defaults and the projection
    (``None``: the bundle's own)."""

    params: tuple[tuple[str, Any], ...] = ()
    projection: str | None = None


def defaults(projection: str | None = None, **params: Any) -> Defaults:
    """Convention defaults, e.g. ``defaults(projection="unit-columns", variant="random-walk")``."""
    return Defaults(tuple(sorted(params.items())), projection)


@dataclass(frozen=True)
class FitContext:
    """What a method that fits its basis to the shape (:attr:`Method.fit`) is given.

    ``mesh`` the mesh value; ``k`` the basis size; ``params`` its validated parameters;
    ``projection`` and ``measure`` the score it should make small (the request's);
    ``solve(stiffness, mass, k)`` the request's eigen solver (returns an Eigenbasis);
    ``progress(text)`` reports a step (may be a no-op).
    """

    mesh: Any
    k: int
    params: Mapping[str, Any]
    projection: str
    measure: str
    solve: Callable[[Any, Any, int], Any]
    progress: Callable[[str], None]


@dataclass(frozen=True)
class Fitted:
    """A fitted basis: the Eigenbasis-like value (eigenvalues (k,), eigenvectors (n, k)
    orthonormal in its mass), the number of tuned parameters (the fairness count of every
    table row) and what was fitted (JSON-serialisable, kept in the basis's provenance; an
    ``"alpha"`` entry is the fitted α the score rows report)."""

    basis: Any
    n_params: int
    info: Mapping[str, Any] = field(default_factory=dict)


FitFn = Callable[[FitContext], Fitted]
#: ``skip(mesh, **params) -> str | None``: a reason to decline the mesh, or None (handled).
SkipFn = Callable[..., "str | None"]


@dataclass(frozen=True, eq=False)
class Method:
    """A metric plug-in.

    Attributes
    ----------
    name : registry key, lower-case with dashes (``"lbo"``); the workflow's method names.
    description : one line for ``shaperep methods``.
    operator : ``operator(mesh, **params) -> (stiffness, mass)`` (see the module docstring).
    parameters : declared parameters; one named ``alpha`` with range [0, 1] makes the method
        searchable (``--alpha auto``).
    label : display name in figures and captions (default: ``name``).
    colour : matplotlib colour in figures (default: one chosen from the name).
    conventions : ``{bundle name: Defaults}``, e.g. ``{"paper": defaults(variant=...)}``.
    properties : mathematical facts the contract tests check (:class:`Property`); for a
        fitted method, facts of its operator before fitting.
    example : parameters of one representative instance (the regression table, tests).
    fit : for a method whose basis is fitted to the shape at k (a tuned metric, a fragment
        basis): ``fit(FitContext) -> Fitted``. Then every run fits; ``operator`` (if given)
        is the operator at the parameters before fitting, which the contract tests check.
    fits : for a fitted method, the (projection, measure) scores its fit can make small
        (``None``: any). A request for another score is refused when it is made (before any
        job), since the fit would optimise a score the row does not report.
    skip : ``skip(mesh, **params) -> str | None`` (benchopt's ``skip``): a one-line reason
        why the method declines this mesh at these (validated) parameters, or ``None`` when
        it handles it. A declined run is no error: it gives score rows with ``status``
        ``"skipped"`` and the ``reason`` (:meth:`skip_reason`); default: every mesh handled.
    """

    name: str
    description: str
    operator: OperatorFn | None
    parameters: tuple[Parameter, ...] = field(default=())
    label: str = ""
    colour: str = ""
    conventions: Mapping[str, Defaults] = field(default_factory=dict)
    properties: tuple[Property, ...] = field(default=())
    example: Mapping[str, Any] = field(default_factory=dict)
    fit: FitFn | None = None
    fits: tuple[tuple[str, str], ...] | None = None
    skip: SkipFn | None = None

    def __post_init__(self) -> None:
        if not NAME_PATTERN.match(self.name):
            raise MethodError(f"method name {self.name!r} must be lower-case letters, digits "
                              "and dashes, starting with a letter")
        if not self.description or "\n" in self.description:
            raise MethodError(f"method {self.name!r}: description must be one non-empty line")
        if self.operator is None and self.fit is None:
            raise MethodError(f"method {self.name!r}: give an operator, a fit, or both")
        for hook in ("operator", "fit", "skip"):
            if getattr(self, hook) is not None and not callable(getattr(self, hook)):
                raise MethodError(f"method {self.name!r}: {hook} must be callable")
        names = [p.name for p in self.parameters]
        if len(set(names)) != len(names):
            raise MethodError(f"method {self.name!r} declares a parameter twice")
        for bundle, d in self.conventions.items():
            self.resolve(dict(d.params))  # a typo in a convention default fails at import
            if not isinstance(d, Defaults):
                raise MethodError(f"method {self.name!r}: conventions[{bundle!r}] must be a "
                                  "Defaults (use shaperep.method.defaults(...))")
        for prop in self.properties:
            self.resolve(prop.params)
        self.resolve(dict(self.example))

    @property
    def has_alpha(self) -> bool:
        return any(p.name == "alpha" for p in self.parameters)

    @property
    def display_label(self) -> str:
        return self.label or self.name

    @property
    def display_colour(self) -> str:
        return self.colour or fallback_colour(self.name)

    def parameter(self, name: str) -> Parameter:
        for p in self.parameters:
            if p.name == name:
                return p
        raise MethodError(f"method {self.name!r} has no parameter {name!r} "
                          f"(parameters: {', '.join(p.name for p in self.parameters) or 'none'})")

    def resolve(self, params: Mapping[str, Any] | None = None) -> dict[str, Any]:
        """Defaults filled in, every value validated; unknown names are an error."""
        params = dict(params or {})
        known = {p.name: p for p in self.parameters}
        unknown = sorted(set(params) - set(known))
        if unknown:
            raise MethodError(f"method {self.name!r} has no parameter {unknown[0]!r} "
                              f"(parameters: {', '.join(known) or 'none'})")
        return {name: p.coerce(params.get(name, p.default)) for name, p in known.items()}

    def convention_defaults(self, bundle: str) -> Defaults:
        return self.conventions.get(bundle, Defaults())

    @property
    def fitted(self) -> bool:
        return self.fit is not None

    def check_fits(self, projection: str, measure: str) -> None:
        """Refuse a (projection, measure) this method's fit cannot make small (:attr:`fits`)."""
        if self.fit is None or self.fits is None or (projection, measure) in self.fits:
            return
        by_projection: dict[str, list[str]] = {}
        for p, m in self.fits:
            by_projection.setdefault(p, []).append(m)
        choices = "; ".join(f"--projection {p} with --measure {' or '.join(ms)}"
                            for p, ms in by_projection.items())
        raise MethodError(f"method {self.name!r} fits its basis to the score it reports and "
                          f"cannot fit projection {projection!r} with measure {measure!r}; "
                          f"it fits {choices}")
    def skip_reason(self, mesh: Any, **params: Any) -> str | None:
        """Why this method declines ``mesh`` at ``params`` (validated first), or ``None``.

        The reason is one line; a ``skip`` hook returning anything but a non-empty string or
        ``None`` is an error of the plug-in.
        """
        if self.skip is None:
            return None
        reason = self.skip(mesh, **self.resolve(params))
        if reason is None:
            return None
        if not isinstance(reason, str) or not reason.strip() or "\n" in reason.strip():
            raise MethodError(f"method {self.name!r}: skip() must return None or a one-line "
                              f"reason, got {reason!r}")
        return reason.strip()

    def build(self, mesh: Any, **params: Any):
        """Validated parameters → (stiffness, mass) as CSR matrices (see the sign convention)."""
        import scipy.sparse as sp

        if self.operator is None:
            raise MethodError(f"method {self.name!r} fits its basis to the shape; it has no "
                              "operator to build")
        stiffness, mass = self.operator(mesh, **self.resolve(params))
        return sp.csr_matrix(stiffness), sp.csr_matrix(mass)

    def as_dict(self) -> dict[str, Any]:
        return {"name": self.name, "description": self.description,
                "label": self.display_label, "colour": self.display_colour,
                "parameters": [p.as_dict() for p in self.parameters],
                "conventions": {b: {"params": dict(d.params), "projection": d.projection}
                                for b, d in self.conventions.items()},
                "properties": [p.describe() for p in self.properties],
                "fitted": self.fitted, "skips": self.skip is not None}


ALPHA = Parameter("alpha", 0.5, "interpolation exponent: 0 is the regular metric", 0.0, 1.0)
EPS = Parameter("eps", 1e-2, "curvature regularisation, as a fraction of the median", 0.0, 10.0)
RADIUS = Parameter("radius", 3, "quadric-fit ring radius (in mean edge lengths)", 1, 10)
MAX_VERTICES = Parameter("max_vertices", 0, "decline meshes with more vertices (0: none), a "
                         "benchmark's cost bound on an expensive fit", 0, 100_000_000)


def decline_above(mesh: Any, max_vertices: int = 0, **_params: Any) -> str | None:
    """A ``skip`` hook for a method with :data:`MAX_VERTICES`: the reason to decline a mesh of
    more than ``max_vertices`` vertices (0: never)."""
    n = int(mesh.n_vertices)
    if max_vertices and n > max_vertices:
        return (f"{n} vertices > max_vertices = {max_vertices} (the configured cost bound of "
                "this fit)")
    return None

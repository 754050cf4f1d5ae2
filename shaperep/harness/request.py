"""One run request: four small frozen values, one per concern, built and validated once.

======================  ===================================================================
piece                   what it says
======================  ===================================================================
:class:`MeshPrep`       which mesh (a spec) and how it is prepared before any operator:
                        ``close_holes``, ``normalise``, ``components``
:class:`MethodSpec`     which method, its parameters (resolved, without α), α (a number,
                        ``"auto"`` for the α search, or None) and the search's ``xtol``,
                        ``anchors`` and ``refines``
:class:`Evaluation`     how the result is scored: ``k`` (or a k rule), ``projection``,
                        ``measure``, and ``k_policy`` when k cuts an eigenvalue cluster
:class:`Execution`      how the numerics run: the eigen ``solver`` and its ``threads``
:class:`Labels`         what the tables call the method and the mesh, and the convention
                        bundle the request was resolved from
======================  ===================================================================

:class:`RunRequest` only composes them. :meth:`RunRequest.create` builds one from a face's
options (:mod:`shaperep.cli`, :mod:`shaperep.api`, the workflow's
:mod:`shaperep.harness.plan`): it resolves the convention bundle once and checks every value,
raising :class:`~shaperep.errors.OptionError` (the field at fault and the problem) that each
face words in its own spelling; everything downstream takes the request as given. What needs
the mesh (the k rule, k ≤ n) is :meth:`Evaluation.for_mesh`, once the mesh is loaded.

:meth:`RunRequest.to_dict` is the workflow's ``params:`` form (flat JSON, so a rule's script
can set ``threads`` by key) and :meth:`RunRequest.from_dict` its trusted inverse: it rebuilds
the pieces of a request the plan already checked, with no registry look-up and no
re-validation.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field, replace
from typing import Any

from shaperep import registry
from shaperep.errors import OptionError
from shaperep.geometry.mesh import NORMALISATIONS
from shaperep.geometry.validation import COMPONENT_POLICIES
from shaperep.harness.conventions import DEFAULT_CONVENTIONS, Conventions, get_conventions
from shaperep.spectral.alpha import ANCHORS, DEFAULT_XTOL, MAX_REFINE
from shaperep.spectral.eigen import DEFAULT_SOLVER, check_solver
from shaperep.spectral.projection import MEASURES, PROJECTIONS

#: What to do when k cuts an eigenvalue cluster (the first-k subspace is then not unique):
#: keep k and warn (the default), extend k to the cluster's end, or shrink it to its start.
K_POLICIES = ("keep", "extend", "shrink")


def _choice(option: str, kind: str, value: Any, allowed: Iterable[str]) -> str:
    allowed = tuple(allowed)
    if value not in allowed:
        raise OptionError(option, "unknown {kind} {value!r}; choose one of {allowed}",
                          kind=kind, value=value, allowed=", ".join(allowed))
    return value


def _positive_int(option: str, value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        raise OptionError(option, "{" + option + "} must be a positive integer, got "
                          "{value!r}", value=value)
    return value


@dataclass(frozen=True)
class MeshPrep:
    """Which mesh and how it is prepared: read and validated, holes closed (``close_holes``),
    rescaled (``normalise``: ``none``, ``area``, ``bbox``), several components refused or
    reduced to the largest (``components``). Loaded by :func:`shaperep.harness.run.prepare`.
    """

    spec: str
    close_holes: bool = False
    normalise: str = "none"
    components: str = "refuse"

    @classmethod
    def create(cls, spec: str, close_holes: bool, normalise: str = "none",
               components: str = "refuse") -> MeshPrep:
        return cls(str(spec), bool(close_holes),
                   _choice("normalise", "normalisation", normalise, NORMALISATIONS),
                   _choice("components", "components policy", components,
                           COMPONENT_POLICIES))


@dataclass(frozen=True)
class MethodSpec:
    """The method (``name``, registered), its parameters fully resolved (declared defaults,
    the convention's, then the user's) without α, and α: a float, ``"auto"`` (the α search,
    to relative tolerance ``xtol`` with ``anchors`` exact anchors and at most ``refines``
    refining solves: :func:`~shaperep.spectral.alpha.search_alpha`) or None (the method has
    no α)."""

    name: str
    params: Mapping[str, Any] = field(default_factory=dict)
    alpha: float | str | None = None
    xtol: float = DEFAULT_XTOL
    anchors: int = len(ANCHORS)
    refines: int = MAX_REFINE

    @classmethod
    def create(cls, plugin: Any, bundle: Conventions, params: Mapping[str, Any] | None,
               alpha: float | str | None, xtol: float = DEFAULT_XTOL,
               anchors: int = len(ANCHORS), refines: int = MAX_REFINE) -> MethodSpec:
        """Check α against the method (and a second α in ``params``), resolve the
        parameters; raise OptionError (or the parameter's MethodError)."""
        params = dict(params or {})
        if "alpha" in params:
            if alpha is not None:
                raise OptionError("alpha", "α given twice: {params} alpha={first} and {alpha} "
                                  "{second}; give one", first=params["alpha"], second=alpha)
            alpha = params.pop("alpha")
        if alpha == "auto" and plugin.fitted:
            raise OptionError("alpha", "method {method!r} fits its own parameters to the "
                              "shape; {alpha} auto does not apply", method=plugin.name)
        if alpha is not None and not plugin.has_alpha:
            raise OptionError("alpha", "method {method!r} has no α parameter (given {alpha} "
                              "{value})", method=plugin.name, value=alpha)
        if alpha is None and plugin.has_alpha:
            alpha = plugin.parameter("alpha").default
        if isinstance(alpha, str) and alpha.strip().lower() == "auto":
            alpha = "auto"
        elif alpha is not None:
            alpha = plugin.parameter("alpha").coerce(alpha)
        resolved = plugin.resolve({**bundle.params_for(plugin), **params,
                                   **({"alpha": 0.0} if plugin.has_alpha else {})})
        resolved.pop("alpha", None)
        if not 0 < float(xtol) < 0.5:
            raise OptionError("xtol", "{xtol} must be in (0, 0.5), got {value!r}", value=xtol)
        if isinstance(anchors, bool) or int(anchors) != anchors or anchors < 3:
            raise OptionError("anchors", "{anchors} must be an integer ≥ 3, got {value!r}",
                              value=anchors)
        if isinstance(refines, bool) or int(refines) != refines or refines < 1:
            raise OptionError("refines", "{refines} must be an integer ≥ 1, got {value!r}",
                              value=refines)
        return cls(plugin.name, resolved, alpha, float(xtol), int(anchors), int(refines))

    @property
    def searches_alpha(self) -> bool:
        return self.alpha == "auto"

    def params_at(self, alpha: float | None = None) -> dict[str, Any]:
        """The operator's parameters, with α (``alpha``, else the fixed α, if any)."""
        value = self.alpha if alpha is None else alpha
        return {**self.params, **({} if value in (None, "auto") else {"alpha": value})}


@dataclass(frozen=True)
class Evaluation:
    """How the result is scored: the first ``k`` basis functions, in ``projection`` and
    ``measure``; ``k_policy`` (:data:`K_POLICIES`) when k cuts an eigenvalue cluster. With a
    k rule (``k_fraction``) k is round(k_fraction · n) clipped to [``k_min``, ``k``], applied
    by :meth:`for_mesh`."""

    k: int
    projection: str = "metric"
    measure: str = "area"
    k_policy: str = "keep"
    k_fraction: float | None = None
    k_min: int = 1

    @classmethod
    def create(cls, plugin: Any, bundle: Conventions, k: int, projection: str | None = None,
               measure: str | None = None, k_policy: str = "keep",
               k_fraction: float | None = None, k_min: int = 1) -> Evaluation:
        """Check k (and its rule), the score's choices against the method (a fitted method
        fits the score it reports), the k policy; raise OptionError."""
        k = _positive_int("k", k)
        projection = _choice("projection", "projection",
                             projection or bundle.projection_for(plugin), PROJECTIONS)
        measure = _choice("measure", "measure", measure or bundle.measure, MEASURES)
        plugin.check_fits(projection, measure)
        if k_policy not in K_POLICIES:
            raise OptionError("k_policy", "{k_policy} must be one of {allowed}, got {value!r}",
                              allowed=", ".join(K_POLICIES), value=k_policy)
        if k_fraction is not None and not (0 < k_fraction <= 1 and 1 <= k_min <= k):
            raise OptionError("k_fraction", "{k}: a fraction must be in (0, 1) and min ≤ max, "
                              "got fraction {fraction}, min {low}, max {high}",
                              fraction=k_fraction, low=k_min, high=k)
        if k_fraction is not None and k_fraction >= 1:
            raise OptionError("k_fraction", "{k}: fraction {fraction} makes k the vertex count "
                              "n, where every basis reconstructs the mesh exactly (the error "
                              "is round-off, not a result); use a fraction below 1",
                              fraction=k_fraction)
        return cls(k, projection, measure, k_policy,
                   None if k_fraction is None else float(k_fraction), int(k_min))

    def for_mesh(self, n_vertices: int, where: str = "mesh") -> Evaluation:
        """This evaluation on a mesh of ``n_vertices`` (``where`` names it in errors): the k
        rule applied, and k ≤ n checked (OptionError on ``k``)."""
        if self.k_fraction is None:
            if self.k > n_vertices:
                raise OptionError("k", "{where}: k = {value} is larger than the mesh's {n} "
                                  "vertices", where=where, value=self.k, n=n_vertices)
            return self
        k = min(self.k, max(self.k_min, round(self.k_fraction * n_vertices)))
        if k >= n_vertices:
            raise OptionError("k_fraction", "k rule (fraction {fraction}, min {low}, max "
                              "{high}) gives k = {value} for a mesh of {n} vertices: with "
                              "k ≥ n every basis reconstructs the mesh exactly (round-off, "
                              "not a result); lower the fraction or min",
                              fraction=self.k_fraction, low=self.k_min, high=self.k, value=k,
                              n=n_vertices)
        return replace(self, k=k, k_fraction=None, k_min=1)

    def projections(self, extra: Iterable[str] = ()) -> list[str]:
        """The evaluation's projection, then the ``extra`` ones (each once)."""
        return list(dict.fromkeys([self.projection, *extra]))

    def measures(self, extra: Iterable[str] = ()) -> list[str]:
        """The evaluation's measure, then the ``extra`` ones (each once)."""
        return list(dict.fromkeys([self.measure, *extra]))


@dataclass(frozen=True)
class Execution:
    """How the numerics run: the eigen ``solver`` (:data:`shaperep.spectral.eigen.SOLVERS`)
    and its CPU budget ``threads`` (None: the solver's own default)."""

    solver: str = DEFAULT_SOLVER
    threads: int | None = None

    @classmethod
    def create(cls, solver: str | None = None, threads: int | None = None) -> Execution:
        return cls(check_solver(solver),
                   None if threads is None else _positive_int("threads", threads))


@dataclass(frozen=True)
class Labels:
    """What score rows call the run: the ``method`` column (a workflow's method key, else
    the method's name), the ``mesh`` column ("" : the mesh's own name) and the
    ``conventions`` bundle the request was resolved from."""

    method: str
    mesh: str = ""
    conventions: str = DEFAULT_CONVENTIONS

    def columns(self) -> dict[str, Any]:
        """Keyword arguments of :func:`shaperep.harness.rows.score_rows`."""
        return {"method": self.method, "conventions": self.conventions,
                "mesh_label": self.mesh or None}


#: The flat form's keys (:meth:`RunRequest.to_dict`): key → (piece, the piece's field).
_FLAT = {"mesh": ("mesh", "spec"), "close_holes": ("mesh", "close_holes"),
         "normalise": ("mesh", "normalise"), "components": ("mesh", "components"),
         "method": ("method", "name"), "params": ("method", "params"),
         "alpha": ("method", "alpha"), "xtol": ("method", "xtol"),
         "anchors": ("method", "anchors"), "refines": ("method", "refines"),
         **{name: ("evaluation", name) for name in ("k", "projection", "measure", "k_policy",
                                                    "k_fraction", "k_min")},
         "solver": ("execution", "solver"), "threads": ("execution", "threads"),
         "label": ("labels", "method"), "mesh_label": ("labels", "mesh"),
         "conventions": ("labels", "conventions")}
_PIECES = {"mesh": MeshPrep, "method": MethodSpec, "evaluation": Evaluation,
           "execution": Execution, "labels": Labels}


@dataclass(frozen=True)
class RunRequest:
    """Everything that determines one score, by concern (see the module docstring)."""

    mesh: MeshPrep
    method: MethodSpec
    evaluation: Evaluation
    execution: Execution
    labels: Labels

    @classmethod
    def create(cls, mesh: str, method: str, k: int, *,
               params: Mapping[str, Any] | None = None,
               alpha: float | str | None = None,
               projection: str | None = None,
               measure: str | None = None,
               conventions: str = DEFAULT_CONVENTIONS,
               solver: str | None = None,
               threads: int | None = None,
               close_holes: bool | None = None,
               normalise: str = "none",
               components: str = "refuse",
               xtol: float = DEFAULT_XTOL,
               anchors: int = len(ANCHORS),
               refines: int = MAX_REFINE,
               label: str = "",
               mesh_label: str = "",
               k_fraction: float | None = None,
               k_min: int = 1,
               k_policy: str = "keep") -> RunRequest:
        """The request of a face's options, checked piece by piece with the convention bundle
        resolved once. Raises :class:`~shaperep.errors.OptionError` for a bad or conflicting
        option (the face words it), MethodError for an unknown method or parameter."""
        bundle = get_conventions(conventions)
        plugin = registry.get(method)
        evaluation = Evaluation.create(plugin, bundle, k, projection, measure, k_policy,
                                       k_fraction, k_min)
        return cls(mesh=MeshPrep.create(mesh, bundle.close_holes if close_holes is None
                                        else close_holes, normalise, components),
                   method=MethodSpec.create(plugin, bundle, params, alpha, xtol, anchors,
                                            refines),
                   evaluation=evaluation, execution=Execution.create(solver, threads),
                   labels=Labels(label or plugin.name, mesh_label, bundle.name))

    def to_dict(self) -> dict[str, Any]:
        """The flat JSON-safe form (the workflow's ``params:``); :meth:`from_dict` inverts
        it."""
        out = {key: getattr(getattr(self, piece), name) for key, (piece, name) in _FLAT.items()}
        out["params"] = dict(out["params"])
        return out

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> RunRequest:
        """The request of a :meth:`to_dict` form, trusted as it is (the plan checked it when
        the workflow was planned): no registry look-up, no re-validation. A key that is not a
        request field is refused (a typo in a rule would otherwise pass unseen)."""
        unknown = sorted(set(data) - set(_FLAT))
        if unknown:
            raise KeyError(f"not fields of a run request: {', '.join(unknown)}")
        parts: dict[str, dict[str, Any]] = {piece: {} for piece in _PIECES}
        for key, value in data.items():
            piece, name = _FLAT[key]
            parts[piece][name] = dict(value) if key == "params" else value
        return cls(**{piece: _PIECES[piece](**values) for piece, values in parts.items()})

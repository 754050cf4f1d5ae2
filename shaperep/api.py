"""The user API behind ``import shaperep``: load a mesh, run a method, score a basis.

Every function builds a :class:`~shaperep.harness.request.RunRequest` (so parameters,
conventions and options are validated exactly as on the command line) and carries it out with
:mod:`shaperep.harness.run`; arguments of the wrong type or value are refused first
(:mod:`shaperep.harness.arguments`: a ``TypeError``/``ValueError`` that is also a
:class:`~shaperep.errors.ShapeRepError`, naming the argument). The request's own
:class:`~shaperep.errors.OptionError` is re-raised worded in this API's spelling
(:data:`SPELLING`: ``k=``, ``alpha=``, ...). ``shaperep/__init__.py``
re-exports these functions with the same signatures; this module is imported on first use.

A ``mesh`` argument is a :class:`~shaperep.geometry.mesh.Mesh` (used as given) or a spec
string (a file, a registry name, ``procedural:NAME[:LEVEL[:NOISE]]``), which is loaded and
prepared (``close_holes``, ``normalisation``, ``components``) as the request says.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from shaperep.errors import MethodError, OptionError
from shaperep.geometry.mesh import Mesh
from shaperep.geometry.sources import load_mesh as _load_mesh
from shaperep.harness import arguments as check
from shaperep.harness.request import RunRequest
from shaperep.harness.run import RunResult, declined, execute
from shaperep.spectral.alpha import AlphaSearchResult
from shaperep.spectral.basis import Eigenbasis
from shaperep.spectral.projection import Projector

#: How this API calls the request's options in messages (an OptionError's fields).
SPELLING = {"alpha": "alpha=", "params": "params=", "k": "k=", "threads": "threads=",
            "k_policy": "k_policy=", "projection": "projection=", "measure": "measure=",
            "normalise": "normalisation=", "components": "components=", "solver": "solver="}
MESH_HINT = "from shaperep.load_mesh, or a mesh spec string"


def load_mesh(spec: str, *, close_holes: bool = False, normalisation: str = "none",
              components: str = "refuse") -> Mesh:
    """Load and validate a mesh (see :func:`shaperep.load_mesh`)."""
    check.check_str(spec, "spec")
    return check.mark_validated(_load_mesh(spec, close_holes=bool(close_holes),
                                           normalisation=normalisation,
                                           components=components))


def run(mesh: Mesh | str, method: str, k: int, *, alpha: float | str | None = None,
        params: Mapping[str, Any] | None = None, projection: str | None = None,
        measure: str | None = None, conventions: str = "principled",
        solver: str | None = None, threads: int | None = None,
        close_holes: bool | None = None, normalisation: str = "none",
        components: str = "refuse", k_policy: str = "keep") -> RunResult:
    """Run one method on one mesh (see :func:`shaperep.run`)."""
    if not isinstance(mesh, str | Mesh):
        check.check_instance(mesh, Mesh, "mesh", MESH_HINT)
    if isinstance(mesh, Mesh):
        check.check_mesh(mesh)
    method = check.check_str(method, "method")
    k = check.check_int(k, "k")
    options: dict[str, Any] = {
        "alpha": check.check_alpha(alpha), "params": check.check_params(params),
        "projection": check.check_str(projection, "projection", optional=True),
        "measure": check.check_str(measure, "measure", optional=True),
        "conventions": check.check_str(conventions, "conventions"),
        "solver": check.check_str(solver, "solver", optional=True),
        "threads": check.check_optional_int(threads, "threads"),
        "k_policy": check.check_str(k_policy, "k_policy")}
    if isinstance(mesh, Mesh):
        given = [name for name, value, default in (
            ("close_holes", close_holes, None), ("normalisation", normalisation, "none"),
            ("components", components, "refuse")) if value != default]
        if given:
            raise check.ArgumentValueError(
                f"{given[0]} prepares a mesh that is loaded from a spec; this Mesh is used as "
                f"given (load it with shaperep.load_mesh(..., {given[0]}=...) instead)")
        spec, prep = mesh.source or mesh.name, {"close_holes": False}
    else:
        spec, prep = mesh, {"close_holes": close_holes, "normalise": normalisation,
                            "components": components}
    try:
        request = RunRequest.create(spec, method, k, **prep, **options)
        return execute(request, mesh if isinstance(mesh, Mesh) else None)
    except OptionError as exc:
        raise exc.spelled(SPELLING) from None


def build_basis(mesh: Mesh | str, method: str, k: int, *, alpha: float | str | None = None,
                params: Mapping[str, Any] | None = None, conventions: str = "principled",
                solver: str | None = None, threads: int | None = None,
                k_policy: str = "keep") -> Eigenbasis:
    """The basis of one method on one mesh (see :func:`shaperep.build_basis`)."""
    result = run(mesh, method, k, alpha=alpha, params=params, conventions=conventions,
                 solver=solver, threads=threads, k_policy=k_policy)
    if result.reason is not None:
        raise MethodError(f"method {method!r} declines this mesh: {result.reason}")
    return result.basis


def score(mesh: Mesh, basis: Eigenbasis, k: int | None = None, *,
          projection: str | None = None, measure: str | None = None) -> float:
    """The error of the k-term reconstruction (see :func:`shaperep.score`)."""
    check.check_instance(mesh, Mesh, "mesh", "from shaperep.load_mesh")
    check.check_mesh(mesh)
    check.check_instance(basis, Eigenbasis, "basis", "from shaperep.build_basis")
    if declined(basis):
        raise check.ArgumentValueError(f"basis: its method declined the mesh "
                                       f"({declined(basis)}); there is nothing to score")
    k = basis.k if k is None else check.check_int(k, "k", 1, basis.k)
    if basis.n != mesh.n_vertices:
        raise check.ArgumentValueError(f"basis has {basis.n} rows but mesh has "
                                       f"{mesh.n_vertices} vertices: not this mesh's basis")
    projection = check.check_str(projection, "projection", optional=True) \
        or basis.info.get("projection", "metric")
    measure = check.check_str(measure, "measure", optional=True) \
        or basis.info.get("measure", "area")
    return Projector(mesh, basis, projection).error(k, measure)


def search_alpha(mesh: Mesh | str, method: str, k: int, *,
                 params: Mapping[str, Any] | None = None, projection: str | None = None,
                 measure: str | None = None, conventions: str = "principled",
                 solver: str | None = None, threads: int | None = None,
                 k_policy: str = "keep") -> AlphaSearchResult:
    """The α search of one method on one mesh (see :func:`shaperep.search_alpha`)."""
    result = run(mesh, method, k, alpha="auto", params=params, projection=projection,
                 measure=measure, conventions=conventions, solver=solver, threads=threads,
                 k_policy=k_policy)
    if result.search is None:
        raise MethodError(f"method {method!r} declines this mesh: {result.reason}")
    return result.search

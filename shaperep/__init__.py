"""shaperep: spectral shape representation with Laplace–Beltrami bases of several metrics.

The user API (what the CLI and the workflow use too; a worked example is docs/api.md)::

    import shaperep
    ball = shaperep.load_mesh("procedural:bumpy-sphere:3")    # registry name, file, procedural
    result = shaperep.run(ball, "interpolated", k=50, alpha="auto")
    result.mse, result.basis, result.rows(), result.search    # score, Eigenbasis, rows, α*
    basis = shaperep.build_basis(ball, "lbo", k=50)            # Eigenbasis: (k,), (n, k), mass
    shaperep.score(ball, basis)                                # ∫|S − Ŝ|² da at k = 50

:data:`__all__` lists exactly that API: :func:`load_mesh`, :func:`run`, :func:`build_basis`,
:func:`score`, :func:`search_alpha` and the types :class:`Mesh`, :class:`Eigenbasis`,
:class:`RunResult`, :class:`AlphaSearchResult`, :class:`ShapeRepError`. The plug-in API for a
new metric is :mod:`shaperep.plugin` (``from shaperep.plugin import Method, Parameter``);
``from shaperep import Method`` still works, for plug-ins written before it.

``import shaperep`` stays light (the command line starts from it): the functions here are thin
wrappers with the full signatures that import :mod:`shaperep.api` on first call, and the four
numerical types (numpy, scipy, libigl behind them) and ``__version__`` are looked up on first
access — the types typed for editors and type checkers by the ``TYPE_CHECKING`` import below.

The layers, bottom up: :mod:`shaperep.geometry` (meshes, operators), :mod:`shaperep.spectral`
(eigenbases, projections, α search), :mod:`shaperep.fitting` (the fitted methods' cores),
:mod:`shaperep.harness` (run requests, jobs, tables, figures), :mod:`shaperep.cli`.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

from shaperep.errors import ShapeRepError

# Backwards-compatible plug-in names (the plug-in API is shaperep.plugin; not in __all__).
from shaperep.method import (  # noqa: F401
    ALPHA,
    EPS,
    RADIUS,
    Method,
    Parameter,
    Property,
    affine_invariant,
    defaults,
    equals,
    intrinsic,
    scale_invariant,
)

if TYPE_CHECKING:
    from shaperep.geometry.mesh import Mesh
    from shaperep.harness.run import RunResult
    from shaperep.spectral.alpha import AlphaSearchResult
    from shaperep.spectral.basis import Eigenbasis

__all__ = ["AlphaSearchResult", "Eigenbasis", "Mesh", "RunResult", "ShapeRepError",
           "__version__", "build_basis", "load_mesh", "run", "score", "search_alpha"]

#: The user API's types, imported on first access (``shaperep.Mesh``): name → module.
_TYPES = {"Mesh": "shaperep.geometry.mesh", "Eigenbasis": "shaperep.spectral.basis",
          "AlphaSearchResult": "shaperep.spectral.alpha", "RunResult": "shaperep.harness.run"}


def __getattr__(name: str) -> Any:
    # Only the four types and the version: their modules import numpy, scipy and libigl (the
    # version: importlib.metadata), which `shaperep --help` must not pay for. Every function
    # of the API is defined below.
    if name in _TYPES:
        from importlib import import_module

        value = getattr(import_module(_TYPES[name]), name)
        globals()[name] = value
        return value
    if name == "__version__":
        from importlib.metadata import PackageNotFoundError, version

        try:
            value = version("shaperep")
        except PackageNotFoundError:  # running from a source tree that is not installed
            value = "0+unknown"
        globals()[name] = value
        return value
    raise AttributeError(f"module 'shaperep' has no attribute {name!r}")


def load_mesh(spec: str, *, close_holes: bool = False, normalisation: str = "none",
              components: str = "refuse") -> Mesh:
    """Load and validate a mesh.

    Parameters
    ----------
    spec : a file (``.obj``, ``.off``, ``.ply``, ``.stl``, ``.mat``), a registry name (e.g.
        ``"horse_ref"``; ``shaperep meshes`` lists them) or ``"procedural:NAME[:LEVEL[:NOISE]]"``.
    close_holes : fill every boundary loop with a fan of triangles first.
    normalisation : ``"none"`` (the file's units), ``"area"`` (total area 1) or ``"bbox"``.
    components : several connected components are refused (``"refuse"``) or reduced to
        the ``"largest"``.

    Returns
    -------
    Mesh
        ``.vertices`` (n, 3) float64 in the file's units, ``.faces`` (m, 3) int64, 0-based;
        ``.notes`` lists every repair made.
    """
    from shaperep import api

    return api.load_mesh(spec, close_holes=close_holes, normalisation=normalisation,
                         components=components)


def run(mesh: Mesh | str, method: str, k: int, *, alpha: float | str | None = None,
        params: Mapping[str, Any] | None = None, projection: str | None = None,
        measure: str | None = None, conventions: str = "principled",
        solver: str | None = None, threads: int | None = None,
        close_holes: bool | None = None, normalisation: str = "none",
        components: str = "refuse", k_policy: str = "keep") -> RunResult:
    """Run one method on one mesh: ``shaperep mse`` as a function.

    Parameters
    ----------
    mesh : a :class:`Mesh` (used as given) or a spec string, loaded and prepared with
        ``close_holes`` (default: the conventions'), ``normalisation`` and ``components``
        (options that only apply to a spec).
    method : a registered method (``shaperep methods``).
    k : number of basis functions, an integer (numpy integers too) in [1, n].
    alpha : α ∈ [0, 1], ``"auto"`` (the α search), or None (the method's default).
    params : the method's other parameters, e.g. ``{"eps": 0.1}``.
    projection, measure : the score (default: the conventions'; ``"metric"``, ``"area"``).
    conventions : ``"principled"`` or ``"paper"`` (the paper's printed choices).
    solver, threads : eigen solver (default ``"ldlt"``) and its CPU budget.
    k_policy : when k cuts an eigenvalue cluster (said by a ``ClusterCutWarning``):
        ``"keep"`` k (the rows say ``cluster_cut``), ``"extend"`` to the cluster's end or
        ``"shrink"`` to its start.

    Returns
    -------
    RunResult
        ``.mse`` (the error at k), ``.basis`` (:class:`Eigenbasis`), ``.search`` (an
        :class:`AlphaSearchResult` when ``alpha="auto"``, else None), ``.rows()`` (the score
        rows, list of dicts: ``pandas.DataFrame(result.rows())`` is a table),
        ``.status``/``.reason`` (``"skipped"`` and why, when the method declines the mesh).
    """
    from shaperep import api

    return api.run(mesh, method, k, alpha=alpha, params=params, projection=projection,
                   measure=measure, conventions=conventions, solver=solver, threads=threads,
                   close_holes=close_holes, normalisation=normalisation,
                   components=components, k_policy=k_policy)


def build_basis(mesh: Mesh | str, method: str, k: int, *, alpha: float | str | None = None,
                params: Mapping[str, Any] | None = None, conventions: str = "principled",
                solver: str | None = None, threads: int | None = None,
                k_policy: str = "keep") -> Eigenbasis:
    """The first k eigenpairs of ``method`` on ``mesh`` (arguments as in :func:`run`).

    Returns
    -------
    Eigenbasis
        ``.eigenvalues`` (k,) ascending, in L⁻² for a mesh in length unit L;
        ``.eigenvectors`` (n, k), M-orthonormal (Φᵀ M Φ = I); ``.mass`` (n, n) sparse;
        ``.info``: the request it was built with (``params``, ``conventions``,
        ``projection``, ``measure``), which :func:`score` honours. ``alpha="auto"`` gives the
        α search's exact basis at α* (``.info["params"]["alpha"]``). A method that declines
        the mesh raises :class:`ShapeRepError` with its reason.
    """
    from shaperep import api

    return api.build_basis(mesh, method, k, alpha=alpha, params=params,
                           conventions=conventions, solver=solver, threads=threads,
                           k_policy=k_policy)


def score(mesh: Mesh, basis: Eigenbasis, k: int | None = None, *,
          projection: str | None = None, measure: str | None = None) -> float:
    """The error of the k-term reconstruction of ``mesh``'s coordinates.

    Parameters
    ----------
    mesh : the mesh the basis was built on (n vertices).
    basis : an :class:`Eigenbasis` with n rows.
    k : terms used, an integer in [1, basis.k] (default: all of them).
    projection, measure : default: those of the request the basis was built with
        (``basis.info``; e.g. unit-columns and Frobenius for the graph Laplacian under
        ``conventions="paper"``), else ``"metric"`` and ``"area"``.

    Returns
    -------
    float
        ``area``: ∫|S − Ŝ|² da in L⁴ (Voronoi areas of ``mesh``); ``frobenius``: ‖X − X̂‖_F
        in L; ``sum-squared``, ``relative-area``: see :mod:`shaperep.spectral.projection`.
    """
    from shaperep import api

    return api.score(mesh, basis, k, projection=projection, measure=measure)


def search_alpha(mesh: Mesh | str, method: str, k: int, *,
                 params: Mapping[str, Any] | None = None, projection: str | None = None,
                 measure: str | None = None, conventions: str = "principled",
                 solver: str | None = None, threads: int | None = None,
                 k_policy: str = "keep") -> AlphaSearchResult:
    """The α ∈ [0, 1] minimising the k-term error (arguments as in :func:`run`).

    Returns
    -------
    AlphaSearchResult
        ``.alpha`` (α*), ``.mse`` (its exact error), ``.samples`` (every (α, error) in
        evaluation order), ``.basis`` (the exact :class:`Eigenbasis` at α*).
    """
    from shaperep import api

    return api.search_alpha(mesh, method, k, params=params, projection=projection,
                            measure=measure, conventions=conventions, solver=solver,
                            threads=threads, k_policy=k_policy)

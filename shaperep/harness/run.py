"""Carrying out a :class:`~shaperep.harness.request.RunRequest`, in one pass: prepare the mesh
→ build the operator (or fit) → solve → evaluate. The CLI, the workflow's jobs and the Python
API (``import shaperep``) all go through :func:`execute` (or :func:`prepare` and
:func:`solve`, its parts).

Each stage reads the request piece it needs once — the mesh preparation
(:func:`prepare`), the evaluation on this mesh (:meth:`Evaluation.for_mesh
<shaperep.harness.request.Evaluation.for_mesh>`: the k rule, k ≤ n), the method's parameters,
the execution's solver — and hands plain values on; nothing returns to the request module.

A method may decline a mesh (:meth:`shaperep.method.Method.skip_reason`): then no operator is
built and the answer is a *declined* basis (:func:`declined`: k = 0, ``info["skipped"]`` the
reason), which every score row of it reports as ``status = "skipped"`` — never an exception.
"""

from __future__ import annotations

import math
import time
import warnings
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
import scipy.sparse as sp

from shaperep import registry
from shaperep.errors import ShapeRepError
from shaperep.geometry.mesh import Mesh
from shaperep.geometry.sources import load_mesh
from shaperep.harness.request import Evaluation, Execution, MeshPrep, RunRequest
from shaperep.harness.rows import score_rows
from shaperep.spectral.alpha import AlphaSample, AlphaSearchResult, search_alpha
from shaperep.spectral.basis import Eigenbasis
from shaperep.spectral.eigen import SolveCache, solve_eigenbasis
from shaperep.spectral.engine.certificate import Certificate
from shaperep.spectral.projection import Projector

Solve = Callable[[Any, Any, int], Eigenbasis]


class ClusterCutWarning(UserWarning):
    """k cuts an eigenvalue cluster: the first-k subspace is not unique (one line, said by the
    CLI as ``shaperep: warning: …`` and by workflow jobs in their logs)."""


def prepare(mesh: MeshPrep) -> Mesh:
    """The mesh, read, validated and prepared (holes, normalisation, components)."""
    return load_mesh(mesh.spec, close_holes=mesh.close_holes, normalisation=mesh.normalise,
                     components=mesh.components)


def declined(basis: Eigenbasis) -> str | None:
    """The reason a declined basis carries (``info["skipped"]``), or None for a real one."""
    reason = basis.info.get("skipped")
    return str(reason) if reason else None


def solver_of(execution: Execution) -> Solve:
    """``solve(stiffness, mass, k)`` with the execution's solver and threads, sharing one
    :class:`~shaperep.spectral.eigen.SolveCache` (a re-solve reuses the factorisations)."""
    cache = SolveCache()

    def solve(stiffness, mass, k: int) -> Eigenbasis:
        return solve_eigenbasis(stiffness, mass, k, execution.solver, execution.threads,
                                cache=cache)

    return solve


def execute(request: RunRequest, mesh: Mesh | None = None,
            progress: Callable[[AlphaSample | str], None] | None = None) -> RunResult:
    """Prepare the mesh (unless ``mesh`` is given), build the operator (searching α if asked)
    or fit, solve, and return the result at the k its policy gives.

    With ``alpha="auto"`` the basis is the α search's own winning exact basis (never solved
    twice); its ``info`` records ``alpha_search_seconds``. A method with a ``fit`` fits its
    basis (``info``: ``n_params``, ``fit``, ``fit_solves``). ``progress`` receives each α
    sample, or a fitted method's steps as text.
    """
    mesh = prepare(request.mesh) if mesh is None else mesh
    evaluation = request.evaluation.for_mesh(mesh.n_vertices, mesh.source or mesh.name)
    start = time.perf_counter()
    basis, search = _basis(request, mesh, evaluation, None, progress, start)
    if "fit" in basis.info:  # a fitted basis is the fit's answer at k, as it is
        return RunResult(replace(request, evaluation=evaluation), mesh, basis, None,
                         basis.seconds)
    k = policy_k(basis, evaluation.k, evaluation.k_policy)
    if k != evaluation.k or basis.k != evaluation.k:
        evaluation = replace(evaluation, k=k)
        basis = basis.prefix(k) if k < basis.k else basis
    return RunResult(replace(request, evaluation=evaluation), mesh, basis, search,
                     time.perf_counter() - start)


def solve(request: RunRequest, mesh: Mesh, k: int | None = None,
          alpha: float | None = None,
          progress: Callable[[str], None] | None = None) -> Eigenbasis:
    """The basis of size k (default: the request's, its k rule applied) at a fixed α
    (default: the request's). A fitted method is fitted at k (its operator before fitting is
    never the answer), its steps reported to ``progress``. A method that declines the mesh
    gives the declined basis (:func:`declined`)."""
    evaluation = request.evaluation
    if k is not None:
        evaluation = replace(evaluation, k=k, k_fraction=None)
    evaluation = evaluation.for_mesh(mesh.n_vertices, mesh.source or mesh.name)
    method = registry.get(request.method.name)
    if method.fitted and alpha is not None:
        raise ShapeRepError(f"method {method.name!r} fits its own parameters; a fixed α does "
                            "not apply")
    if alpha is None and request.method.searches_alpha and not method.fitted:
        raise ShapeRepError("solve() needs a fixed α; use execute() to search for it")
    return _basis(request, mesh, evaluation, alpha, progress, time.perf_counter())[0]


def _basis(request: RunRequest, mesh: Mesh, evaluation: Evaluation, alpha: float | None,
           progress: Callable | None, start: float) -> tuple[Eigenbasis, AlphaSearchResult | None]:
    """The one path of :func:`execute` and :func:`solve`, once the evaluation is for this mesh:
    the declined basis, or a fit, or an α search, or one solve at the fixed α; then the k
    policy (:func:`_k_policy`) and the provenance in ``basis.info``."""
    spec, execution = request.method, request.execution
    method = registry.get(spec.name)
    params = spec.params_at(alpha)  # α included when fixed; without it for a search
    where = f"{mesh.source or mesh.name}: {request.labels.method}"

    def provenance(chosen: float | None) -> dict[str, Any]:
        return {"mesh": mesh.name, "n_vertices": mesh.n_vertices, "method": spec.name,
                "params": params if chosen is None else {**params, "alpha": chosen},
                "conventions": request.labels.conventions,
                "projection": evaluation.projection, "measure": evaluation.measure}

    reason = method.skip_reason(mesh, **params)
    if reason is not None:
        n = mesh.n_vertices  # no eigenpairs, an identity mass: saved and loaded as any basis
        return Eigenbasis(np.zeros(0), np.zeros((n, 0)), sp.identity(n, format="csr"), 0.0,
                          "none", 0.0, {**provenance(None), "skipped": reason}), None
    solve_at = solver_of(execution)
    if method.fitted:
        fitted, n_solves = fit_method(method, mesh, evaluation.k, params,
                                      evaluation.projection, evaluation.measure,
                                      execution.solver, execution.threads, progress)
        seconds = time.perf_counter() - start
        fitted_alpha = fitted.info.get("alpha") if method.has_alpha else None
        return replace(fitted.basis, seconds=seconds).with_info(
            **provenance(fitted_alpha), n_params=int(fitted.n_params), fit=dict(fitted.info),
            fit_solves=n_solves, alpha_search_seconds=seconds), None
    if alpha is None and spec.searches_alpha:
        def build(a: float | None = None):
            return method.build(mesh, **params, **({} if a is None else {"alpha": a}))

        found = search_alpha(mesh, build, evaluation.k, projection=evaluation.projection,
                             measure=evaluation.measure, solve=solve_at, xtol=spec.xtol,
                             anchors=spec.anchors, refines=spec.refines, progress=progress)
        basis = _k_policy(where, evaluation.k_policy, mesh.n_vertices, found.basis,
                          lambda k2: solve_at(*build(found.alpha), k2))
        return basis.with_info(**provenance(found.alpha),
                               alpha_search_seconds=time.perf_counter() - start,
                               alpha_engine=found.engine, alpha_solves=found.n_solves), found
    stiffness, mass = method.build(mesh, **params)
    basis = solve_at(stiffness, mass, evaluation.k)
    basis = _k_policy(where, evaluation.k_policy, mesh.n_vertices, basis,
                      lambda k2: solve_at(stiffness, mass, k2))
    return basis.with_info(**provenance(None)), None


def _k_policy(where: str, policy: str, n: int, basis: Eigenbasis,
              resolve: Callable[[int], Eigenbasis]) -> Eigenbasis:
    """Say in one line when k cuts an eigenvalue cluster; with ``policy`` extend, re-solve to
    the cluster's end (``resolve``). (``shrink`` needs no other basis: the scores are taken at
    the cluster's start, :func:`policy_k`; ``keep`` marks the rows ``cluster_cut``.)"""
    info = basis.info.get("certificate")
    if not info or not info.get("cluster_cut"):
        return basis
    certificate = Certificate(**info)
    cut = (f"{where}: k = {basis.k} cuts a {certificate.multiplicity}-fold cluster at "
           f"λ ≈ {certificate.lambda_k:.6g}")
    if policy == "extend":
        if certificate.k_cluster_end > n:
            raise ShapeRepError(f"{where}: k_policy extend needs k = "
                                f"{certificate.k_cluster_end} > n = {n}")
        warnings.warn(f"{cut}; extended to k = {certificate.k_cluster_end} (k_policy extend)",
                      ClusterCutWarning, stacklevel=3)
        return resolve(certificate.k_cluster_end)
    if policy == "shrink":
        if certificate.k_cluster_start < 1:
            raise ShapeRepError(f"{where}: k_policy shrink: the cluster at λ ≈ "
                                f"{certificate.lambda_k:.6g} starts the spectrum (use extend)")
        warnings.warn(f"{cut}; scored at k = {certificate.k_cluster_start} (k_policy shrink)",
                      ClusterCutWarning, stacklevel=3)
        return basis
    warnings.warn(f"{where}: {certificate.describe()}", ClusterCutWarning, stacklevel=3)
    return basis


def policy_k(basis: Eigenbasis, k: int, policy: str) -> int:
    """The k a score is taken at: k itself, or (``extend``/``shrink``) the edge of the
    eigenvalue cluster k cuts, when the basis holds it."""
    from shaperep.spectral.engine.certificate import cluster_at

    if policy == "keep" or declined(basis):  # a declined mesh has no clusters
        return k
    cluster = cluster_at(basis.eigenvalues, min(k, basis.k), basis.info.get("certificate"))
    if not cluster["cluster_cut"]:
        return k
    if policy == "extend" and cluster["k_cluster_end"] <= basis.k:
        return int(cluster["k_cluster_end"])
    if policy == "shrink" and cluster["k_cluster_start"] >= 1:
        return int(cluster["k_cluster_start"])
    return k


@dataclass(frozen=True, eq=False)
class RunResult:
    """What one request produced: the mesh, the basis of size k, and the α search (if any).

    ``request`` is the request as carried out (its evaluation at the k scored: the k rule
    and the k policy applied). ``status`` is ``"skipped"`` when the method declined the mesh
    (``reason`` says why; the basis is then the declined one, ``mse`` NaN, ``search`` None),
    else ``"ok"``.
    """

    request: RunRequest
    mesh: Mesh
    basis: Eigenbasis
    search: AlphaSearchResult | None
    seconds: float

    @property
    def alpha(self) -> float | None:
        return self.basis.info.get("params", {}).get("alpha")

    @property
    def reason(self) -> str | None:
        """Why the method declined the mesh, or None when it ran."""
        return declined(self.basis)

    @property
    def status(self) -> str:
        return "ok" if self.reason is None else "skipped"

    @property
    def mse(self) -> float:
        """The error at the request's k in its measure and projection (NaN if skipped)."""
        if self.reason is not None:
            return math.nan
        evaluation = self.request.evaluation
        return Projector(self.mesh, self.basis, evaluation.projection).error(
            evaluation.k, evaluation.measure)

    def rows(self, ks: Iterable[int] | None = None, projections: Sequence[str] = (),
             measures: Sequence[str] = ()) -> list[dict[str, Any]]:
        """Score rows (:mod:`shaperep.harness.rows`): the request's projection and measure
        first, then the extra ones, for every k in ``ks`` (default: the request's k)."""
        evaluation = self.request.evaluation
        return score_rows(self.mesh, self.basis, ks or [evaluation.k],
                          evaluation.projections(projections), evaluation.measures(measures),
                          **self.request.labels.columns())


def fit_method(method, mesh: Mesh, k: int, params: Mapping[str, Any], projection: str,
               measure: str, solver: str | None = None, threads: int | None = None,
               progress: Callable[[str], None] | None = None) -> tuple[Any, int]:
    """Fit a method with a ``fit`` (:attr:`shaperep.method.Method.fit`) to ``mesh`` at k for
    the score (projection, measure): its :class:`~shaperep.method.Fitted` and the number of
    exact solves the fit made. The fitted basis must be (n, k)."""
    from shaperep.method import FitContext

    calls = []
    cache = SolveCache()

    def solve_at(stiffness, mass, count):
        calls.append(count)
        return solve_eigenbasis(stiffness, mass, count, solver, threads, cache=cache)

    context = FitContext(mesh, k, params, projection, measure, solve_at,
                         progress or (lambda text: None))
    fitted = method.fit(context)
    if fitted.basis.k != k or fitted.basis.n != mesh.n_vertices:
        raise ShapeRepError(f"method {method.name!r} returned a basis of shape "
                            f"{fitted.basis.eigenvectors.shape}, not ({mesh.n_vertices}, {k})")
    return fitted, len(calls)

"""The plug-in :attr:`~shaperep.method.Method.fit` hooks of the fitted methods: glue between a
:class:`~shaperep.method.FitContext` (mesh, k, the request's score and solver) and the cores
(:mod:`.tuning`, :mod:`.fragments`), returning a :class:`~shaperep.method.Fitted` basis with
its parameter count."""

from __future__ import annotations

import numpy as np
import scipy.linalg
import scipy.sparse as sp

from shaperep.errors import NumericalError, ShapeRepError
from shaperep.fitting.fit_scores import FRAGMENT_SCORES, TUNED_SCORES
from shaperep.fitting.fragments import fragment_basis
from shaperep.fitting.tuning import Family, tune
from shaperep.geometry.operators import cotan_stiffness, voronoi_areas
from shaperep.method import FitContext, Fitted
from shaperep.spectral.basis import Eigenbasis
from shaperep.spectral.checks import relative_residuals
from shaperep.spectral.eigen import solve_eigenbasis
from shaperep.spectral.reduced import symmetric

# TUNED_SCORES: the scores a tuned method is fitted for, and the objective :func:`tune`
# minimises for each: ``area`` (Σ a|x − x̂|², area-optimal x̂) for the area measures,
# ``frobenius`` (Σ|x − x̂|², metric x̂ = ΦΦᵀM(θ)X) for the paper's; each measure is a monotone
# function of its objective (relative-area divides by the shape's second moment, frobenius
# takes the square root), so the minimiser is the same and never worse than the start under
# the score the row reports. FRAGMENT_SCORES: the fragment basis is orthonormal in the inner
# product of the measure (the Voronoi areas for the area measures, the identity for the
# others), so its metric projection is that measure's least squares.


def objective_for(projection: str, measure: str) -> str:
    """The objective :func:`tune` minimises for a request's score (:data:`TUNED_SCORES`);
    another score cannot be fitted and is refused."""
    try:
        return TUNED_SCORES[(projection, measure)]
    except KeyError:
        raise ShapeRepError(f"a tuned method cannot be fitted for projection {projection!r} "
                            f"with measure {measure!r} (it fits {sorted(TUNED_SCORES)})"
                            ) from None


def reported(value: float, measure: str, areas: np.ndarray, x: np.ndarray) -> float:
    """An objective value (:func:`objective_for`) as the score the row reports."""
    if measure == "frobenius":
        return float(np.sqrt(value))
    if measure == "relative-area":
        centroid = areas @ x / areas.sum()
        return float(value / (areas @ ((x - centroid) ** 2).sum(axis=1)))
    return float(value)


def start_alpha(context: FitContext, family: Family) -> float:
    """α* of the family at β = 0 (the interpolated metric) for the request's score at k:
    the package's α search (:func:`~shaperep.spectral.alpha.search_alpha`, xtol 0.02)."""
    from shaperep.spectral.alpha import search_alpha

    def build(alpha: float):
        return family.operators(np.r_[alpha, np.zeros(family.n_params - 1)])

    found = search_alpha(context.mesh, build, context.k, projection=context.projection,
                         measure=context.measure, solve=context.solve, xtol=0.02)
    context.progress(f"fit: start at the interpolated α* = {found.alpha:.4f} "
                     f"({context.measure} {found.mse:.6g})")
    return float(found.alpha)


def fit_family(context: FitContext, family: Family, theta0: np.ndarray,
               max_solves: int) -> Fitted:
    """The :attr:`shaperep.method.Method.fit` of a tuned method: :func:`tune` the family for
    the request's score at k with the request's solver, and return the basis (its first k
    pairs) with n_params = the family's parameter count and the fitted θ in ``info``."""
    k, n = context.k, family.areas.shape[0]
    if k + 3 > n:  # the model's span: k < p ≤ n − 2 exact eigenpairs
        raise ShapeRepError(f"{family.kind} fits at k in a span of more than k exact "
                            f"eigenpairs (at most n − 2), so it needs k ≤ n − 3: k = {k}, "
                            f"n = {n}; use k ≤ {n - 3} or a finer mesh")
    objective = objective_for(context.projection, context.measure)

    solves = [0]

    def report(step: dict) -> None:
        solves[0] += 1
        context.progress(f"fit: exact solve {solves[0]}/{max_solves}, score at k = "
                         f"{step['at_k']:.6g} ({'accepted' if step['accepted'] else 'rejected'})")

    result = tune(family, np.asarray(context.mesh.vertices), k, objective=objective,
                  theta0=theta0, max_solves=max_solves, solve=context.solve,
                  anchor_k=min(k + max(20, k // 2), n - 2), inner_maxiter=20,
                  progress=report)
    x = np.asarray(context.mesh.vertices)
    info = {"objective": objective, "theta": [float(t) for t in result.theta],
            **({"alpha": float(result.theta[0])} if family.names[0] == "alpha" else {}),
            "names": list(family.names), "exact_solves": result.n_solves,
            "reduced_evaluations": result.evaluations,
            # in the score the row reports (band 0: the exact score at k)
            "projection": context.projection, "measure": context.measure,
            "start_score": reported(result.history[0]["at_k"], context.measure,
                                    family.areas, x),
            "fitted_score": reported(result.value, context.measure, family.areas, x)}
    return Fitted(result.basis.prefix(k), family.n_params, info)


def fit_fragments(context: FitContext, parts: int, width: float, partition: str,
                  eps: float, alpha_grid: int = 6, alpha_sweeps: int = 1) -> Fitted:
    """The fragment basis of :func:`~shaperep.fitting.fragments.fragment_basis` for the
    mesh's coordinates at k, as a basis orthonormal in the inner product of the request's
    measure (:data:`FRAGMENT_SCORES`): the Voronoi areas for the area measures (so the metric
    and the area-optimal projections coincide: the least squares in the original area), the
    identity for ``frobenius``/``sum-squared`` (the metric projection is then the Euclidean
    least squares, which that measure's error is the minimum of).

    The basis is the Rayleigh–Ritz basis of the LBO in the fragment span (eigenvalues: Ritz
    values; residual: theirs as LBO eigenpairs, large — the fragments are not eigenfunctions
    of one operator); a prefix k' < k is its k' smoothest functions. n_params = 2P − 1 (α per
    part and the k split). P is capped so that every part has ≥ 50 vertices and ≥ 8 functions
    on average. ``alpha_grid`` α_p values per part (equispaced in [0, 1]; 6 is
    :data:`~shaperep.fitting.fragments.ALPHA_GRID`) and ``alpha_sweeps`` joint α sweeps bound
    the per-part α search's local solves.
    """
    mesh, k = context.mesh, context.k
    n = len(mesh.vertices)
    if (context.projection, context.measure) not in FRAGMENT_SCORES:
        raise ShapeRepError(f"the fragment basis cannot be fitted for projection "
                            f"{context.projection!r} with measure {context.measure!r} (it "
                            f"fits {sorted(FRAGMENT_SCORES)})")
    euclidean = context.measure in ("frobenius", "sum-squared")
    parts = max(1, min(parts, n // 50, k // 8))  # each part: ≥ 50 vertices, ≥ 8 functions
    context.progress(f"fit: fragment basis, {parts} parts, k = {k}")

    def solve_part(stiffness, mass, count):
        # a part's support may be a thin or disconnected patch (several null modes): if the
        # request's engine refuses it, the reference solver (ARPACK shift-invert) does it
        try:
            return context.solve(stiffness, mass, count)
        except NumericalError as exc:
            context.progress(f"fit: a part's eigenproblem fell back to arpack ({exc})")
            return solve_eigenbasis(stiffness, mass, count, "arpack")

    fb = fragment_basis(mesh, k, parts, x=np.asarray(mesh.vertices), width=width,
                        partition_method=partition, eps=eps, solve=solve_part,
                        grid=tuple(round(float(a), 12) for a in np.linspace(0, 1, alpha_grid)),
                        alpha_sweeps=alpha_sweeps,
                        inner=np.ones(n) if euclidean else None)
    if fb.k < k:
        raise ShapeRepError(f"the fragment basis has only {fb.k} independent functions for "
                            f"k = {k}")
    # Rayleigh–Ritz of the LBO in the fragment span: the same span (so the same score at k),
    # ordered by Dirichlet energy like every other basis, with meaningful eigenvalues (Ritz
    # values, ≥ the LBO's) and their true residuals as eigenpairs of the LBO
    stiffness, mass = cotan_stiffness(mesh), sp.diags(fb.areas).tocsr()
    q = fb.orthonormal
    ritz, rotation = scipy.linalg.eigh(symmetric(q.T @ (stiffness @ q)))
    phi = q @ rotation
    residual = float(relative_residuals(stiffness, mass, ritz, phi).max())
    basis = Eigenbasis(ritz, phi, mass, residual, "fragments")
    table = fb.part_table(np.asarray(mesh.vertices))
    x, areas = np.asarray(mesh.vertices), voronoi_areas(mesh)
    info = {"projection": "Euclidean least squares" if euclidean else
            "area-optimal (least squares in the original area)",
            "parts": table, "n_parts": fb.n_parts, "labels": [int(v) for v in fb.labels],
            **{key: value for key, value in fb.info.items() if key != "alpha_search"},
            # in the score the row reports: the greedy pass at the searched α_p (the start of
            # the exact-error refinement) and the answer
            "measure": context.measure,
            "start_score": reported(fb.info["start_error"], context.measure, areas, x),
            "fitted_score": reported(fb.info["error"], context.measure, areas, x)}
    return Fitted(basis, 2 * fb.n_parts - 1, info)


def fit_ofp(context: FitContext, threshold: float) -> Fitted:
    """The orthogonalized Fourier polynomial basis (:mod:`~shaperep.spectral.ofp`) of the
    mesh's LBO at k: the smallest K whose order-2 products leave k functions after the
    threshold, in the authors' order (not an eigenbasis: ``eigenvalues`` holds each
    function's Dirichlet energy qᵀ W q, which need not ascend; ``residual`` is theirs as LBO
    eigenpairs). The basis is orthonormal in the Voronoi areas, so the metric and area-optimal
    projections coincide. n_params = 0: K follows from k and nothing is fitted to the
    coordinates."""
    from shaperep.geometry.operators import mass_matrix
    from shaperep.spectral.ofp import ofp_basis

    mesh, k = context.mesh, context.k
    n = len(mesh.vertices)
    stiffness, mass = cotan_stiffness(mesh), mass_matrix(mesh, "voronoi")
    solved: list[Eigenbasis] = []

    def phi_of(K: int) -> np.ndarray:
        if not solved or solved[-1].k < K + 1:
            count = min(n - 1, max(K + 1, 2 * solved[-1].k if solved else K + 9))
            context.progress(f"fit: {count} LBO eigenpairs for the products")
            solved.append(context.solve(stiffness, mass, count))
        return solved[-1].eigenvectors[:, :K + 1]

    found, K = ofp_basis(phi_of, mass, k, n, threshold)
    q = found.functions
    energy = np.einsum("ij,ij->j", q, stiffness @ q)
    residual = float(relative_residuals(stiffness, mass, energy, q).max())
    context.progress(f"fit: OFP of K = {K} eigenfunctions, {found.dropped} products dropped")
    info = {"K": K, "threshold": threshold, "dropped": found.dropped,
            "order": "the authors' (φ_0..φ_K, then φ_iφ_j lexicographic)",
            "projection": "area-optimal (orthonormal in the Voronoi areas)",
            "generators": [list(index) for index in found.indices]}
    return Fitted(Eigenbasis(energy, q, mass, residual, "ofp"), 0, info)

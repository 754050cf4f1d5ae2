"""Fragment bases: one eigenbasis per part of the surface, blended by a partition of unity.

The paper's unshown second idea ("concatenating fragments from each basis, where each fragment
is associated to a different part of the shape"), built as a partition-of-unity basis:

1. partition the surface into P parts and build smooth weights χ_p (:mod:`.partition`);
2. on the support R_p of χ_p solve the interpolated-metric eigenproblem of the sub-surface
   (cotangent stiffness of R_p, natural boundary, mass diag(a_i w_i^α_p) with the *global*
   curvature weight w = |K| + ε·median|K|), each part with its own α_p;
3. the fragment functions are χ_p φ_j^(p) (zero outside R_p). Since Σ_p χ_p = 1 and every
   local basis holds the constants, the union reproduces constants, and the blend is as smooth
   as χ: no seams;
4. the budget of k functions is shared: a greedy rule adds, one at a time, the next function
   of the part whose next few functions (a lookahead ``window``) reduce the area error
   Σ a_i |x_i − x̂_i|² most on average. Each part's selection is a prefix of its eigenbasis,
   so "k_p allocated to part p" is well defined;
5. the union is not orthogonal: the selected functions are orthonormalised in the *original*
   area inner product (Voronoi areas a) in greedy order, Q (n, k). The reconstruction is the
   **area-optimal least-squares projection** X̂ = Q Qᵀ A X, and every prefix Q[:, :k'] spans the
   greedy allocation with budget k' (one basis serves every k' ≤ k).

α_p is searched per part on a grid, minimising Σ_i a_i χ_p(i) |x_i − f_p(i)|² over f_p in the
span of the part's first k_p functions (k_p from a first greedy pass at a common α). By
convexity |Σ_p χ_p e_p|² ≤ Σ_p χ_p |e_p|², so the sum of these local errors bounds the error
of the blended reconstruction: the search minimises a bound that decouples the parts. Then
(``refine``) the counts are improved by exchange moves and α_p by coordinate steps, both on the
*exact* joint error, evaluated from the Gram matrix of all candidates (:class:`GramSelection`).

The allocation and α_p depend on the signal X they were built for (the shape's coordinates);
another signal (another pose) reuses the basis with its own area-optimal coefficients.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
import scipy.sparse.csgraph as csgraph

from shaperep.errors import ShapeRepError
from shaperep.fitting.partition import (
    DEFAULT_WIDTH,
    blas_limited,
    edge_graph,
    partition,
    partition_of_unity,
    supports,
)
from shaperep.fitting.selection import GramSelection, greedy_select
from shaperep.geometry.curvature import gaussian_curvature, regularised_abs
from shaperep.geometry.operators import cotan_stiffness, voronoi_areas
from shaperep.spectral.eigen import solve_eigenbasis

PROJECTION = "area-optimal"
ALPHA_GRID = (0.0, 0.2, 0.4, 0.6, 0.8, 1.0)
DEFAULT_MARGIN = 0.1


@dataclass(frozen=True)
class _Sub:
    """A sub-surface: vertices (n_r, 3), faces (m_r, 3) re-indexed, ``index`` (n_r,) global."""

    vertices: np.ndarray
    faces: np.ndarray
    index: np.ndarray


def region(mesh, support: np.ndarray, margin: float = 0.0) -> _Sub:
    """The faces touching the support (vertex indices) grown by the graph distance ``margin``
    (in L), and their vertices, re-indexed."""
    inside = np.zeros(len(mesh.vertices), dtype=bool)
    inside[support] = True
    if margin > 0:
        dist = csgraph.dijkstra(edge_graph(mesh), indices=support, min_only=True,
                                limit=margin * 1.0001)
        inside |= dist <= margin
    faces = np.asarray(mesh.faces)[inside[mesh.faces].any(axis=1)]
    index = np.unique(faces)
    local = np.full(len(mesh.vertices), -1)
    local[index] = np.arange(len(index))
    return _Sub(np.asarray(mesh.vertices)[index], local[faces], index)


def curvature_weight(mesh, eps: float = 1e-2) -> np.ndarray:
    """w = |K| + ε·median|K| (n,), K by angle defect: the ``interpolated`` method's weight."""
    return regularised_abs(gaussian_curvature(mesh), eps)


def local_eigenbasis(sub: _Sub, weight: np.ndarray, alpha: float, count: int,
                     solve: Callable = solve_eigenbasis) -> np.ndarray:
    """First ``count`` eigenvectors (n_r, count) of the interpolated metric on a sub-surface:
    W_r φ = λ diag(a_r ∘ w_r^α) φ, natural (Neumann) boundary; ``weight`` is the global w (n,)."""
    count = min(count, len(sub.index))
    mass = sp.diags(voronoi_areas(sub) * weight[sub.index] ** alpha).tocsr()
    return solve(cotan_stiffness(sub), mass, count).eigenvectors


@dataclass(frozen=True)
class FragmentBasis:
    """k functions in greedy order, area-orthonormalised; projection is area-optimal.

    Attributes
    ----------
    orthonormal : (n, k) Q, Qᵀ A Q = I in the original Voronoi areas; prefixes are budgets.
    functions : (n, k) the fragment functions χ_p φ_j^(p) in the same (greedy) order.
    part_of, index_in_part : (k,) int, the part p and the eigenfunction index j of each.
    gains : (k,) decrease of Σ a |x − x̂|² (L⁴) by each greedy step, for the signal built on.
    areas : (n,) Voronoi areas a (L²) of the mesh the basis was built on.
    chi : (n, P) the partition of unity; labels : (n,) the parts.
    alphas : (P,) α_p of each part's metric.
    projection : always ``"area-optimal"`` (the union is not orthogonal in any metric).
    """

    orthonormal: np.ndarray
    functions: np.ndarray
    part_of: np.ndarray
    index_in_part: np.ndarray
    gains: np.ndarray
    areas: np.ndarray
    chi: np.ndarray
    labels: np.ndarray
    alphas: np.ndarray
    projection: str = PROJECTION
    info: dict = field(default_factory=dict)

    @property
    def k(self) -> int:
        return int(self.orthonormal.shape[1])

    @property
    def n_parts(self) -> int:
        return int(self.chi.shape[1])

    def allocation(self, k: int | None = None) -> np.ndarray:
        """Functions per part (P,) among the first k; sums to k."""
        k = self.k if k is None else k
        return np.bincount(self.part_of[:k], minlength=self.n_parts)

    def reconstruct(self, x: np.ndarray, k: int | None = None,
                    areas: np.ndarray | None = None) -> np.ndarray:
        """Area-optimal least squares X̂ (n, 3) from the first k functions; ``areas`` (n,) of
        the signal's own surface (another pose), default the basis's."""
        k = self.k if k is None else k
        if not 1 <= k <= self.k:
            raise ShapeRepError(f"k = {k} is outside [1, {self.k}]")
        q = self.orthonormal[:, :k]
        if areas is None:
            return q @ (q.T @ (self.areas[:, None] * x))
        weighted = q * areas[:, None]
        return q @ np.linalg.solve(q.T @ weighted, weighted.T @ x)

    def error(self, x: np.ndarray, k: int | None = None, measure: str = "area",
              areas: np.ndarray | None = None) -> float:
        """``area``: Σ a_i |x_i − x̂_i|² (L⁴); ``frobenius``: ‖X − X̂‖_F (L)."""
        err2 = ((x - self.reconstruct(x, k, areas)) ** 2).sum(axis=1)
        if measure == "area":
            return float((self.areas if areas is None else areas) @ err2)
        if measure == "frobenius":
            return float(np.sqrt(err2.sum()))
        raise ShapeRepError(f"measure must be area or frobenius, got {measure!r}")

    def part_table(self, x: np.ndarray, k: int | None = None) -> list[dict]:
        """Per part: vertices (labels), support size, k allocated, α, share of the area error
        (the error at each vertex attributed to the parts by χ)."""
        k = self.k if k is None else k
        err2 = self.areas * ((x - self.reconstruct(x, k)) ** 2).sum(axis=1)
        share = (self.chi * err2[:, None]).sum(axis=0) / err2.sum()
        alloc = self.allocation(k)
        return [{"part": p, "vertices": int((self.labels == p).sum()),
                 "support": int((self.chi[:, p] > 0).sum()), "k": int(alloc[p]),
                 "alpha": float(self.alphas[p]), "error_share": float(share[p])}
                for p in range(self.n_parts)]


def part_alpha(sub: _Sub, chi_p: np.ndarray, weight: np.ndarray, x: np.ndarray,
               areas: np.ndarray, k_p: int, grid: Sequence[float] = ALPHA_GRID,
               solve: Callable = solve_eigenbasis) -> tuple[float, dict[float, float]]:
    """α minimising the part's local bound Σ a_i χ_p(i) |x_i − f_p(i)|² (f_p: weighted least
    squares in the first k_p local functions), on ``grid`` then at ± half the grid step
    around the best; returns (α, {α: bound})."""
    omega = (areas * chi_p)[sub.index]
    xs = x[sub.index]
    sw = np.sqrt(omega)[:, None]
    values: dict[float, float] = {}

    def bound(alpha: float) -> float:
        alpha = round(float(np.clip(alpha, 0.0, 1.0)), 6)
        if alpha not in values:
            phi = local_eigenbasis(sub, weight, alpha, k_p, solve)
            coef, *_ = np.linalg.lstsq(sw * phi, sw * xs, rcond=None)
            values[alpha] = float(omega @ ((xs - phi @ coef) ** 2).sum(axis=1))
        return values[alpha]

    for alpha in grid:
        bound(alpha)
    best = min(values, key=values.get)
    half = 0.5 * float(np.min(np.diff(sorted(grid)))) if len(grid) > 1 else 0.0
    for alpha in (best - half, best + half):
        bound(alpha)
    return min(values, key=values.get), values


@blas_limited
def fragment_basis(mesh, k: int, n_parts: int = 8, *, x: np.ndarray | None = None,
                   alpha: float | None = None, alpha0: float = 0.5,
                   grid: Sequence[float] = ALPHA_GRID, partition_method: str = "spectral",
                   labels: np.ndarray | None = None, width: float = DEFAULT_WIDTH,
                   margin: float = DEFAULT_MARGIN, window: int = 4,
                   refine: bool = True, alpha_sweeps: int = 1, alpha_step: float = 0.1,
                   weight: np.ndarray | None = None, eps: float = 1e-2,
                   inner: np.ndarray | None = None,
                   solve: Callable = solve_eigenbasis) -> FragmentBasis:
    """Build a fragment basis of k functions for the signal x (default the coordinates).

    Parameters
    ----------
    mesh : object with ``vertices`` (n, 3) and ``faces`` (m, 3).
    k : the shared budget; n_parts : P (ignored when ``labels`` is given).
    alpha : one α for every part (no search); None: per-part search on ``grid`` after a first
        greedy pass with α = ``alpha0`` everywhere.
    partition_method : ``spectral`` or ``geodesic``; labels : (n,) to use a given partition.
    width : partition-of-unity blend half-width (fraction of D = √(area / P)).
    margin : the local eigenproblem is solved on the support of χ_p grown by margin · D
        (graph distance), so the natural-boundary layer falls where χ_p = 0.
    window : greedy lookahead (see :func:`greedy_select`).
    refine : after the greedy, improve the counts by exchange moves (``GramSelection.exchange``);
        the final order is the greedy order restricted to the refined counts, so prefixes are
        nested (a prefix k' < k is a greedy allocation inside the refined one).
    alpha_sweeps : with the α search, coordinate sweeps that try α_p ± ``alpha_step`` per part
        on the *exact* joint error (other parts fixed), each followed by exchange moves.
    weight : (n,) curvature weight w (default |K| + ε·median|K|): any positive field gives
        "any metric" diag(a ∘ w^α).
    inner : (n,) weights of the inner product the error is measured and the basis
        orthonormalised in (default: the Voronoi areas, the ``area`` measure; ones: the
        Euclidean ``sum-squared`` one).
    solve : ``solve(stiffness, mass, k) -> Eigenbasis``.

    Errors in ``inner`` (``info``): ``first_pass_error`` of the greedy pass at α = ``alpha0``
    everywhere, ``start_error`` of the greedy pass at the searched α_p (what ``refine``
    starts from; the α search minimises a per-part bound, so this can be above the first
    pass), ``error`` of the answer — never above ``start_error``: the exchanges and α steps
    accept only moves that lower the exact error.
    """
    x = np.asarray(mesh.vertices if x is None else x, dtype=np.float64)
    areas = voronoi_areas(mesh)  # geometry: part sizes and the blend width
    inner = areas if inner is None else np.asarray(inner, dtype=np.float64)

    def error_of(q: np.ndarray) -> float:
        return float(inner @ ((x - q @ (q.T @ (inner[:, None] * x))) ** 2).sum(axis=1))
    weight = curvature_weight(mesh, eps) if weight is None else np.asarray(weight)
    if labels is None:
        labels = partition(mesh, n_parts, partition_method, solve=solve)
    chi = partition_of_unity(mesh, labels, width)
    diameter = np.sqrt(areas.sum() / chi.shape[1])
    subs = [region(mesh, s, margin * diameter) for s in supports(chi)]
    share = np.array([areas[s.index].sum() for s in subs])
    share /= share.sum()
    weights = [chi[:, p] for p in range(len(subs))]

    def candidates(alphas, counts):
        return [(s.index, weights[p][s.index][:, None]
                 * local_eigenbasis(s, weight, alphas[p], counts[p], solve))
                for p, s in enumerate(subs)]

    first = [math.ceil(2.5 * k * share[p]) + 20 for p in range(len(subs))]
    alphas = np.full(len(subs), alpha0 if alpha is None else alpha, dtype=np.float64)
    counts = first
    result = greedy_select(candidates(alphas, first), inner, x, k, window)
    first_pass_error = error_of(result[0])
    searched: list[dict[float, float]] = []
    if alpha is None:
        k_first = np.bincount(result[2], minlength=len(subs))
        for p, s in enumerate(subs):
            values = {}
            if k_first[p] >= 2:
                alphas[p], values = part_alpha(s, weights[p], weight, x, inner,
                                               int(k_first[p]), grid, solve)
            searched.append(values)
        counts = [max(2 * int(kp) + 20, first[p]) for p, kp in enumerate(k_first)]
        result = greedy_select(candidates(alphas, counts), inner, x, k, window)
    info = {"n_parts": chi.shape[1], "partition": partition_method, "width": width,
            "margin": margin, "window": window, "alpha_search": searched, "greedy_error": float(
                inner @ (x * x).sum(axis=1) - result[4].sum()),
            "support_area_sum": float(sum(areas[s.index].sum() for s in subs) / areas.sum())}
    start_error = error_of(result[0])
    if refine:
        cands = candidates(alphas, counts)
        gram = GramSelection(cands, inner, x)
        alloc, value = gram.exchange(np.bincount(result[2], minlength=len(subs)))
        for _ in range(alpha_sweeps if alpha is None else 0):
            for p, s in enumerate(subs):  # joint α: exact error, other parts fixed
                for trial in (alphas[p] - alpha_step, alphas[p] + alpha_step):
                    if not 0.0 <= trial <= 1.0 or alloc[p] < 2:
                        continue
                    funcs = weights[p][s.index][:, None] * local_eigenbasis(
                        s, weight, trial, counts[p], solve)
                    previous = cands[p]
                    gram.replace(p, s.index, funcs)
                    trial_value = gram.error(alloc)
                    if trial_value < value:
                        alphas[p], value, cands[p] = trial, trial_value, (s.index, funcs)
                    else:
                        gram.replace(p, *previous)
            alloc, value = gram.exchange(alloc)
        info.update(refined_error=value, refine_evaluations=gram.evaluations)
        trimmed = [(index, funcs[:, :c]) for (index, funcs), c in zip(cands, alloc, strict=True)]
        result = greedy_select(trimmed, inner, x, int(alloc.sum()), window)
    info.update(first_pass_error=first_pass_error, start_error=start_error,
                error=error_of(result[0]))
    q, funcs, part_of, index_in, gains = result
    return FragmentBasis(q, funcs, part_of, index_in, gains, inner, chi, np.asarray(labels),
                         alphas, PROJECTION, info)

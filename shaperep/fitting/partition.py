"""Surface partitions and smooth, compactly supported partitions of unity.

A *partition* is a label per vertex, shape (n,) int in [0, P), every part edge-connected:

- ``spectral``: k-means on the first d non-constant LBO eigenfunctions scaled by 1/√λ (a
  truncated commute-time embedding; parts follow limbs, head, torso);
- ``geodesic``: farthest-point seeds in the edge-length graph distance, Voronoi cells of the
  seeds (parts of similar diameter, connected by construction).

A *partition of unity* (PU) turns the labels into P smooth weights χ_p ≥ 0 with Σ_p χ_p = 1 at
every vertex (:func:`partition_of_unity`): each part's indicator is diffused by one implicit
heat step, h_p = (A + tW)⁻¹ A 1_p (Σ_p h_p = 1 exactly because W1 = 0), and the smoothstep of a
ramp of h_p is renormalised. χ_p is exactly 1 deep inside part p, exactly 0 far from it (compact
support, so a fragment basis on the support is local) and smooth in between: the blend zone has
a half-width of about ``width`` × the mean part diameter √(area / P).
"""

from __future__ import annotations

import functools
from collections.abc import Callable

import numpy as np
import scipy.sparse as sp
import scipy.sparse.csgraph as csgraph
import scipy.sparse.linalg as spla
from scipy.cluster.vq import kmeans2
from threadpoolctl import threadpool_limits

from shaperep.errors import ShapeRepError
from shaperep.geometry.operators import cotan_stiffness, voronoi_areas
from shaperep.spectral.eigen import DEFAULT_THREADS, solve_eigenbasis

PARTITION_METHODS = ("spectral", "geodesic")
DEFAULT_WIDTH = 0.1
DEFAULT_THRESHOLD = 0.25
SEED = 12
TIE = 1e-9  # relative: distances this close count as equal (farthest-point ties)


def blas_limited(fn: Callable) -> Callable:
    """Run ``fn`` with BLAS/LAPACK threads pinned to the solvers' default (one: on a shared
    2-core machine two BLAS threads per process thrash; benchmarks/bench_threads.py)."""

    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        with threadpool_limits(limits=DEFAULT_THREADS):
            return fn(*args, **kwargs)

    return wrapper


def edge_graph(mesh) -> sp.csr_matrix:
    """Symmetric vertex graph (n, n) weighted by Euclidean edge length (in L)."""
    f = np.asarray(mesh.faces)
    i = np.concatenate([f[:, 0], f[:, 1], f[:, 2]])
    j = np.concatenate([f[:, 1], f[:, 2], f[:, 0]])
    length = np.linalg.norm(mesh.vertices[i] - mesh.vertices[j], axis=1)
    n = len(mesh.vertices)
    g = sp.csr_matrix((length, (i, j)), shape=(n, n))
    g = g.maximum(g.T)
    return g.tocsr()


def _make_connected(labels: np.ndarray, graph: sp.csr_matrix, areas: np.ndarray) -> np.ndarray:
    """Keep each label's largest (by area) connected piece; regrow the rest from neighbours;
    renumber the surviving labels 0..P'-1 in order of their smallest vertex index."""
    labels = labels.copy()
    for lab in np.unique(labels):
        idx = np.flatnonzero(labels == lab)
        count, comp = csgraph.connected_components(graph[idx][:, idx], directed=False)
        if count > 1:
            keep = np.argmax(np.bincount(comp, weights=areas[idx]))
            labels[idx[comp != keep]] = -1
    adjacency = graph.tocoo()
    while np.any(labels < 0):
        src, dst = adjacency.row, adjacency.col
        grow = (labels[src] < 0) & (labels[dst] >= 0)
        if not np.any(grow):
            raise ShapeRepError("mesh graph is not connected; partition needs one component")
        target = np.full(len(labels), -1)
        target[src[grow]] = labels[dst[grow]]  # any labelled neighbour (the last one wins)
        labels = np.where((labels < 0) & (target >= 0), target, labels)
    _, first = np.unique(labels, return_index=True)
    order = np.argsort(np.argsort(first))
    return order[np.searchsorted(np.unique(labels), labels)]


def spectral_partition(mesh, n_parts: int, n_eigs: int | None = None, *,
                       solve: Callable = solve_eigenbasis, seed: int = SEED) -> np.ndarray:
    """Labels (n,) from k-means in the embedding φ_j / √λ_j, j = 1..d (d = ``n_eigs``,
    default max(n_parts, 6)); deterministic for a fixed ``seed``. Every part is connected;
    fewer than ``n_parts`` labels come back if k-means leaves a cluster empty."""
    n = len(mesh.vertices)
    if n_parts < 1 or n_parts > n:
        raise ShapeRepError(f"n_parts = {n_parts} must be in [1, {n}]")
    if n_parts == 1:
        return np.zeros(n, dtype=np.int64)
    d = int(n_eigs or max(n_parts, 6))
    basis = solve(cotan_stiffness(mesh), sp.diags(voronoi_areas(mesh)).tocsr(), d + 1)
    embed = basis.eigenvectors[:, 1:] / np.sqrt(basis.eigenvalues[1:])
    _, labels = kmeans2(embed, n_parts, iter=50, minit="++", rng=np.random.default_rng(seed))
    return _make_connected(labels, edge_graph(mesh), voronoi_areas(mesh))


def _farthest(dist: np.ndarray) -> int:
    """The first vertex within a relative ``TIE`` of the largest distance: on a symmetric
    mesh many vertices tie, and round-off (a rigid motion of the mesh) must not pick
    another one."""
    return int(np.flatnonzero(dist >= dist.max() * (1.0 - TIE))[0])


def geodesic_partition(mesh, n_parts: int, start: int = 0) -> np.ndarray:
    """Labels (n,) of the graph-geodesic Voronoi cells of ``n_parts`` farthest-point seeds
    (the first seed is the vertex farthest from ``start``)."""
    n = len(mesh.vertices)
    if n_parts < 1 or n_parts > n:
        raise ShapeRepError(f"n_parts = {n_parts} must be in [1, {n}]")
    graph = edge_graph(mesh)
    dist = csgraph.dijkstra(graph, indices=start)
    seeds = [_farthest(dist)]
    best = csgraph.dijkstra(graph, indices=seeds[0])
    labels = np.zeros(n, dtype=np.int64)
    for p in range(1, n_parts):
        seeds.append(_farthest(best))
        d = csgraph.dijkstra(graph, indices=seeds[-1])
        closer = d < best * (1.0 - TIE)  # a tie stays with the earlier seed
        labels[closer], best = p, np.minimum(best, d)
    return _make_connected(labels, graph, voronoi_areas(mesh))


def partition(mesh, n_parts: int, method: str = "spectral", *,
              solve: Callable = solve_eigenbasis) -> np.ndarray:
    """Labels (n,) int by ``spectral`` or ``geodesic`` partitioning (see the module doc)."""
    if method == "spectral":
        return spectral_partition(mesh, n_parts, solve=solve)
    if method == "geodesic":
        return geodesic_partition(mesh, n_parts)
    raise ShapeRepError(f"partition method must be one of {PARTITION_METHODS}, got {method!r}")


def smoothstep(r: np.ndarray) -> np.ndarray:
    """3r² − 2r³ on [0, 1], clipped outside: C¹, 0 → 0, 1 → 1."""
    r = np.clip(r, 0.0, 1.0)
    return r * r * (3.0 - 2.0 * r)


def partition_of_unity(mesh, labels: np.ndarray, width: float = DEFAULT_WIDTH,
                       threshold: float = DEFAULT_THRESHOLD) -> np.ndarray:
    """Smooth weights χ (n, P), χ ≥ 0, rows summing to 1, χ_p = 1 deep inside part p.

    Parameters
    ----------
    mesh : object with ``vertices`` (n, 3) and ``faces`` (m, 3).
    labels : (n,) int part labels 0..P-1 (e.g. from :func:`partition`).
    width : half-width of the blend zone as a fraction of the mean part diameter
        D = √(area / P). One implicit heat step h_p = (A + tW)⁻¹ A 1_p with
        √t = width · D / ln(1/τ − 1) decays across a straight part boundary like
        ½ exp(−d/√t), so τ < h_p < 1 − τ on a band of half-width ≈ width · D.
        ``width = 0`` gives the sharp indicators.
    threshold : τ; χ̃_p = smoothstep((h_p − τ) / (1 − 2τ)), χ = χ̃ / Σ_q χ̃_q. Lowered where
        needed so that at every vertex some h_p exceeds it (then the normaliser is > 0).
    """
    labels = np.asarray(labels)
    n_parts = int(labels.max()) + 1
    n = len(labels)
    indicator = np.zeros((n, n_parts))
    indicator[np.arange(n), labels] = 1.0
    if n_parts == 1 or width <= 0:
        return indicator
    areas = voronoi_areas(mesh)
    tau = float(threshold)
    sqrt_t = width * np.sqrt(areas.sum() / n_parts) / np.log(1.0 / tau - 1.0)
    system = (sp.diags(areas) + sqrt_t**2 * cotan_stiffness(mesh)).tocsc()
    heat = spla.splu(system).solve(areas[:, None] * indicator)
    tau = min(tau, 0.9 * float(heat.max(axis=1).min()))
    ramp = smoothstep((heat - tau) / (1.0 - 2.0 * tau))
    return ramp / ramp.sum(axis=1, keepdims=True)


def supports(chi: np.ndarray) -> list[np.ndarray]:
    """For every part p, the vertex indices (sorted) where χ_p > 0."""
    return [np.flatnonzero(chi[:, p] > 0) for p in range(chi.shape[1])]

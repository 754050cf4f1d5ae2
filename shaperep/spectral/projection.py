"""Projecting coordinates onto a basis, reconstructing them, and measuring the error.

The signal is the vertex coordinates X (n, 3), each column a function on the surface.

Projections (coefficients C (k, 3) of X in a basis Φ (n, k) with mass M):

- ``metric``: C = Φᵀ M X, the orthogonal projection in the basis's own inner product (the
  paper's ⟨f, φ_i⟩ in the metric that defines the basis). The default.
- ``area-optimal``: C = (Φᵀ A Φ)⁻¹ Φᵀ A X, least squares in the *original* surface's area
  inner product A (Voronoi areas), i.e. the best X̂ in span Φ for the ``area`` measure.
- ``unit-columns``: every φ_i scaled to unit Euclidean length, C = Φᵀ X (MATLAB's
  ``V*(V'*x)``); not an orthogonal projection unless Φ is Euclidean-orthonormal. This is how the
  paper's graph-Laplacian numbers were obtained (see docs/reproduction.md).

Measures (of the per-vertex error e_i = |v_i − v̂_i|, with a_i the original Voronoi areas):

- ``area``: Σ a_i e_i², the paper's definition ∫_S |S − Ŝ|² da, in L⁴. The default.
- ``frobenius``: ‖X − X̂‖_F = √(Σ e_i²), unweighted and not squared, in L: the measure the
  paper's printed numbers follow.
- ``sum-squared``: Σ e_i², in L².
- ``relative-area``: Σ a_i e_i² / Σ a_i |v_i − v̄|² (v̄ the area centroid), dimensionless.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass

import numpy as np

from shaperep.errors import ShapeRepError
from shaperep.geometry.mesh import Mesh
from shaperep.geometry.operators import voronoi_areas
from shaperep.spectral.basis import Eigenbasis, scaled_gram

PROJECTIONS = ("metric", "area-optimal", "unit-columns")
EXACT_FLOOR = 1e-20
"""A reconstruction whose area-weighted error ∫|S − Ŝ|² da is below this fraction of the shape's
second moment ∫|x − x̄|² da (x̄ the area centroid) is *exact*: what is left is round-off (k = n
gives ≈ 1e-30 relative). Its scores, in every measure, are not results: tables say ``exact``,
the leaderboard neither ranks nor divides them, the invariance view reports no change on them.
The one place this floor is stated (docs/robustness.md quotes it)."""


def second_moment(areas: np.ndarray, x: np.ndarray) -> float:
    """∫|x − x̄|² da of a shape (L⁴): areas (n,), coordinates x (n, 3)."""
    centroid = areas @ x / areas.sum()
    return float(areas @ ((x - centroid) ** 2).sum(axis=1))
DEFAULT_PROJECTION = "metric"


def _area(err2: np.ndarray, areas: np.ndarray, x: np.ndarray) -> float:
    return float(areas @ err2)


def _frobenius(err2: np.ndarray, areas: np.ndarray, x: np.ndarray) -> float:
    return float(np.sqrt(err2.sum()))


def _sum_squared(err2: np.ndarray, areas: np.ndarray, x: np.ndarray) -> float:
    return float(err2.sum())


def _relative_area(err2: np.ndarray, areas: np.ndarray, x: np.ndarray) -> float:
    centroid = areas @ x / areas.sum()
    return float(areas @ err2 / (areas @ ((x - centroid) ** 2).sum(axis=1)))


Measure = Callable[[np.ndarray, np.ndarray, np.ndarray], float]
MEASURES: dict[str, Measure] = {
    "area": _area,
    "frobenius": _frobenius,
    "sum-squared": _sum_squared,
    "relative-area": _relative_area,
}
DEFAULT_MEASURE = "area"


def check_choice(kind: str, value: str, allowed: Iterable[str]) -> None:
    allowed = tuple(allowed)
    if value not in allowed:
        raise ShapeRepError(f"unknown {kind} {value!r}; choose one of {', '.join(allowed)}")


@dataclass(frozen=True)
class Reconstruction:
    """X̂ (n, 3) for one k, and the per-vertex error |v_i − v̂_i| (n,) in L."""

    k: int
    reconstructed: np.ndarray
    vertex_error: np.ndarray

    def exact(self, mesh: Mesh, areas: np.ndarray | None = None) -> bool:
        """Whether the reconstruction is exact up to round-off (:data:`EXACT_FLOOR`)."""
        a = voronoi_areas(mesh) if areas is None else areas
        with np.errstate(over="ignore", under="ignore"):
            error = float(a @ self.vertex_error**2)
        return error <= EXACT_FLOOR * second_moment(a, mesh.vertices)

    def measure(self, name: str, mesh: Mesh, areas: np.ndarray | None = None) -> float:
        check_choice("measure", name, MEASURES)
        a = voronoi_areas(mesh) if areas is None else areas
        with np.errstate(over="ignore"):
            value = MEASURES[name](self.vertex_error**2, a, mesh.vertices)
        if not np.isfinite(value):
            raise ShapeRepError(f"the {name} error is not finite ({value}): at this mesh's "
                                "scale it overflows float64 (area-weighted errors are in "
                                "length⁴); use --measure frobenius or rescale the mesh")
        return value


class Projector:
    """Reconstructs a mesh's coordinates from prefixes of one basis.

    Built once per (mesh, basis, projection); :meth:`reconstruct` then serves every k ≤ k_max
    without re-solving (for ``metric`` and ``unit-columns`` the coefficients of a prefix are a
    prefix of the coefficients; ``area-optimal`` solves a k×k system per k).
    """

    def __init__(self, mesh: Mesh, basis: Eigenbasis, projection: str = DEFAULT_PROJECTION):
        check_choice("projection", projection, PROJECTIONS)
        if basis.n != mesh.n_vertices:
            raise ShapeRepError(f"basis has {basis.n} rows but mesh {mesh.name} has "
                                f"{mesh.n_vertices} vertices")
        self.mesh, self.basis, self.projection = mesh, basis, projection
        self.areas = voronoi_areas(mesh)
        x = mesh.vertices
        phi = basis.eigenvectors
        if projection == "metric":
            self._phi = phi
            self._coeffs = phi.T @ (basis.mass @ x)
        elif projection == "unit-columns":
            self._phi = phi / np.linalg.norm(phi, axis=0)
            self._coeffs = self._phi.T @ x
        else:
            self._phi = phi
            root = np.sqrt(self.areas)
            self._gram = scaled_gram(root, phi)  # ΦᵀAΦ by one SYRK
            self._rhs = phi.T @ (self.areas[:, None] * x)

    def coefficients(self, k: int) -> np.ndarray:
        """Coefficients (k, 3) of the k-term reconstruction."""
        if not 1 <= k <= self.basis.k:
            raise ShapeRepError(f"k = {k} is outside [1, {self.basis.k}] (the basis size)")
        if self.projection == "area-optimal":
            return np.linalg.solve(self._gram[:k, :k], self._rhs[:k])
        return self._coeffs[:k]

    def reconstruct(self, k: int) -> Reconstruction:
        """The k-term reconstruction from the exact coefficients."""
        return self.reconstruct_from(self.coefficients(k))

    def reconstruct_from(self, coefficients: np.ndarray) -> Reconstruction:
        """The reconstruction from given coefficients (k, 3) (e.g. quantised ones) in this
        projection's functions (unit columns for ``unit-columns``)."""
        k = coefficients.shape[0]
        if not 1 <= k <= self.basis.k:
            raise ShapeRepError(f"k = {k} is outside [1, {self.basis.k}] (the basis size)")
        x_hat = self._phi[:, :k] @ coefficients
        err = np.linalg.norm(self.mesh.vertices - x_hat, axis=1)
        return Reconstruction(k, x_hat, err)

    def error(self, k: int, measure: str = DEFAULT_MEASURE) -> float:
        return self.reconstruct(k).measure(measure, self.mesh, self.areas)

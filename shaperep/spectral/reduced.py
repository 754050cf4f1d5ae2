"""Rayleigh–Ritz in a fixed subspace, evaluated in reduced coordinates.

For a fixed orthonormal U (n × p) — the union of a few exact eigenbases — the Rayleigh–Ritz
basis of (S_α, M_α) in span U approximates the exact one at nearby parameters. Everything that
touches n rows except Uᵀ M_α U (one SYRK) and Uᵀ M_α X is precomputed once per U, so an
approximate score costs n·p² + O(p³) flops (a SYRK and a p × p divide-and-conquer eigh) instead
of a sparse solve. :mod:`shaperep.spectral.alpha` uses it to draw the error-vs-α curve and to
place its exact solves.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg
import scipy.linalg.blas
import scipy.sparse as sp

from shaperep.geometry.mesh import Mesh
from shaperep.geometry.operators import voronoi_areas
from shaperep.spectral.projection import MEASURES, PROJECTIONS, check_choice


def symmetric(g: np.ndarray) -> np.ndarray:
    """(G + Gᵀ)/2: the symmetric part (Gram matrices symmetric to round-off)."""
    return 0.5 * (g + g.T)


class ReducedModel:
    """Reconstruction error of the Rayleigh–Ritz basis in span U, in reduced coordinates.

    U (n, p) has orthonormal columns. With X = U X_U + R (R ⟂ U, Euclidean) and the
    reconstruction X̂ = U Y, the error is X − X̂ = R + U Z with Z = X_U − Y, so

    * area measure: Σ a_i |e_i|² = RᵀAR + 2 tr(Zᵀ UᵀAR) + tr(Zᵀ UᵀAU Z);
    * Euclidean (frobenius, sum-squared): ‖R‖² + ‖Z‖² (R ⟂ U);

    which avoids cancelling the O(|X|²) terms. Y per projection, with Φ = U C (C: p × k):
    ``metric`` C c with c = Cᵀ(Uᵀ M_α X); ``area-optimal`` C (CᵀUᵀAUC)⁻¹ CᵀUᵀAX;
    ``unit-columns`` C N⁻² Cᵀ UᵀX with N² = diag(CᵀC) (UᵀU = I).
    """

    def __init__(self, mesh: Mesh, u: np.ndarray, k: int, projection: str, measure: str,
                 stiffness: sp.spmatrix | None = None):
        check_choice("projection", projection, PROJECTIONS)
        check_choice("measure", measure, MEASURES)
        self.u = np.asfortranarray(u)
        self.k, self.projection, self.measure = k, projection, measure
        x = mesh.vertices
        a = voronoi_areas(mesh)
        self.x = x
        self.ux = self.u.T @ x
        r = x - self.u @ self.ux
        self.rr = float((r * r).sum())
        self.rar = float(a @ (r * r).sum(axis=1))
        self.uar = self.u.T @ (a[:, None] * r)
        self.uau = self._gram(a)
        self.uax = self.u.T @ (a[:, None] * x)
        centroid = a @ x / a.sum()
        self.spread = float(a @ ((x - centroid) ** 2).sum(axis=1))
        self.su = None if stiffness is None else self.project(stiffness)

    def _gram_upper(self, diag: np.ndarray) -> np.ndarray:
        """The upper triangle of Uᵀ diag(d) U (p × p; d > 0) by one SYRK on √d · U: half
        the flops of a GEMM, measured 1.7–2× faster at n = 15768, p = 1100 on one thread."""
        return scipy.linalg.blas.dsyrk(1.0, np.sqrt(diag)[:, None] * self.u, trans=1,
                                       lower=0)

    def _gram(self, diag: np.ndarray) -> np.ndarray:
        """Uᵀ diag(d) U (p × p), both triangles."""
        upper = self._gram_upper(diag)
        return upper + np.triu(upper, 1).T

    def project(self, matrix: sp.spmatrix) -> np.ndarray:
        return symmetric(self.u.T @ (sp.csr_matrix(matrix) @ self.u))

    def ritz(self, mass: np.ndarray | sp.spmatrix, stiffness: sp.spmatrix | None = None):
        """Ritz values (k,) and coefficients C (p, k) of (S_α, M_α) in U; mass a diagonal (n,)
        or a sparse matrix."""
        su = self.su if stiffness is None else self.project(stiffness)
        # (eigh reads the upper triangles only: su is symmetric, mu may be upper-only)
        mu = self._gram_upper(mass) if isinstance(mass, np.ndarray) else self.project(mass)
        # all p pairs by divide and conquer is faster than the subset driver for p ≲ 2k
        lam, c = scipy.linalg.eigh(su, mu, lower=False, driver="gvd",
                                   overwrite_a=stiffness is not None, overwrite_b=True,
                                   check_finite=False)
        return lam[:self.k], c[:, :self.k]

    def error(self, mass: np.ndarray | sp.spmatrix, stiffness: sp.spmatrix | None = None,
              ) -> float:
        _, c = self.ritz(mass, stiffness)
        if self.projection == "metric":
            if isinstance(mass, np.ndarray):
                umx = self.u.T @ (mass[:, None] * self.x)
            else:
                umx = self.u.T @ (mass @ self.x)
            y = c @ (c.T @ umx)
        elif self.projection == "area-optimal":
            gram = c.T @ (self.uau @ c)
            y = c @ np.linalg.solve(gram, c.T @ self.uax)
        else:
            norms2 = (c * c).sum(axis=0)
            y = (c / norms2) @ (c.T @ self.ux)
        z = self.ux - y
        if self.measure in ("area", "relative-area"):
            value = self.rar + 2.0 * float((z * self.uar).sum()) + float((z * (self.uau @ z)).sum())
            value = max(value, 0.0)
            return value / self.spread if self.measure == "relative-area" else value
        value = max(self.rr + float((z * z).sum()), 0.0)
        return float(np.sqrt(value)) if self.measure == "frobenius" else value

"""The plug-in API: everything a metric author needs, in one import.

A metric is one file defining ``METHOD = Method(...)`` (README, "Adding a metric")::

    from shaperep.plugin import ALPHA, Method, conformal_mass, cotan_stiffness, equals

The declaration types are :class:`Method`, :class:`Parameter` and :class:`Property` (built with
:func:`equals`, :func:`scale_invariant`, :func:`intrinsic`, :func:`affine_invariant`), the
shared parameters :data:`ALPHA`, :data:`EPS`, :data:`RADIUS`, convention defaults
(:func:`defaults`), and for a method that fits its basis :class:`FitContext` and
:class:`Fitted`. The sign convention is declared once, in :mod:`shaperep.method`: an operator
returns ``(stiffness, mass)``, sparse (n, n), stiffness symmetric positive semidefinite, mass
symmetric positive definite; the basis solves stiffness φ = λ · mass φ.

The building blocks below are the ones the shipped metrics use, with the signatures of
:mod:`shaperep.geometry.operators` and :mod:`shaperep.geometry.curvature`. Importing this
module stays light (no numpy, scipy or libigl until a block is called), so a plug-in that
imports it at the top does not slow ``shaperep methods`` down.

The user API (loading meshes, running methods, scores) is :mod:`shaperep` itself.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from shaperep.errors import MethodError
from shaperep.method import (
    ALPHA,
    EPS,
    MAX_VERTICES,
    PROPERTY_KINDS,
    RADIUS,
    Defaults,
    FitContext,
    Fitted,
    Method,
    Parameter,
    Property,
    affine_invariant,
    decline_above,
    defaults,
    equals,
    intrinsic,
    scale_invariant,
)

if TYPE_CHECKING:
    import numpy as np
    import scipy.sparse as sp

    from shaperep.geometry.mesh import Mesh

__all__ = ["ALPHA", "EPS", "MAX_VERTICES", "PROPERTY_KINDS", "RADIUS", "Defaults",
           "FitContext", "Fitted", "Method", "MethodError", "Parameter", "Property",
           "affine_invariant", "anisotropic_operator", "conformal_mass", "cotan_stiffness",
           "decline_above", "defaults", "equals",
           "face_shape_operators", "gaussian_curvature", "graph_laplacian", "intrinsic",
           "mass_matrix", "principal_curvatures", "regularised_abs", "scale_invariant",
           "voronoi_areas"]


# --------------------------------------------------------------------------- operators


def cotan_stiffness(mesh: Mesh) -> sp.csr_matrix:
    """Cotangent stiffness W = −cotmatrix, (n, n) symmetric PSD, dimensionless, rows sum to 0."""
    from shaperep.geometry import operators

    return operators.cotan_stiffness(mesh)


def mass_matrix(mesh: Mesh, kind: str = "voronoi") -> sp.csr_matrix:
    """Mass (n, n) in L²: lumped ``voronoi`` (default), lumped ``barycentric`` or consistent
    ``full`` P1."""
    from shaperep.geometry import operators

    return operators.mass_matrix(mesh, kind)


def voronoi_areas(mesh: Mesh) -> np.ndarray:
    """Mixed Voronoi vertex areas a_i, shape (n,), in L²."""
    from shaperep.geometry import operators

    return operators.voronoi_areas(mesh)


def conformal_mass(mesh: Mesh, vertex_weights: np.ndarray | None = None,
                   face_weights: np.ndarray | None = None,
                   kind: str = "lumped") -> sp.csr_matrix:
    """The Voronoi mass reweighted by a conformal factor w > 0, (n, n) in L² · [w]: give
    exactly one of ``vertex_weights`` (n,) or ``face_weights`` (m,); ``kind`` ``lumped``
    (diag(a_i w_i)) or ``full`` (consistent P1)."""
    from shaperep.geometry import operators

    return operators.conformal_mass(mesh, vertex_weights, face_weights, kind)


def anisotropic_operator(mesh: Mesh, metric: np.ndarray,
                         frames: np.ndarray | None = None) -> tuple[sp.csr_matrix,
                                                                    sp.csr_matrix]:
    """(stiffness, mass) of the P1 FEM for a per-face metric tensor: ``metric`` (m, 2, 2) SPD
    in each face's tangent frame (identity = the induced metric, i.e. ``lbo``)."""
    from shaperep.geometry import operators

    return operators.anisotropic_operator(mesh, metric, frames)


def graph_laplacian(mesh: Mesh, variant: str = "combinatorial") -> tuple[sp.csr_matrix,
                                                                           sp.csr_matrix]:
    """Connectivity-only (stiffness, mass): ``combinatorial``, ``random-walk`` or
    ``symmetric``."""
    from shaperep.geometry import operators

    return operators.graph_laplacian(mesh, variant)


# --------------------------------------------------------------------------- curvature


def principal_curvatures(mesh: Mesh, radius: int = 3) -> tuple[np.ndarray, np.ndarray,
                                                                np.ndarray, np.ndarray]:
    """Quadric-fit principal directions and curvatures: d1 (n, 3), d2 (n, 3), κ1 (n,),
    κ2 (n,) in L⁻¹ with κ1 ≥ κ2; ``radius`` in mean edge lengths."""
    from shaperep.geometry import curvature

    return curvature.principal_curvatures(mesh, radius)


def gaussian_curvature(mesh: Mesh, estimator: str = "angle-defect",
                       radius: int = 3) -> np.ndarray:
    """Gaussian curvature per vertex, shape (n,), in L⁻²: ``angle-defect`` or ``quadric``."""
    from shaperep.geometry import curvature

    return curvature.gaussian_curvature(mesh, estimator, radius)


def regularised_abs(values: np.ndarray, eps: float = 1e-2,
                    what: str = "Gaussian curvature") -> np.ndarray:
    """|x| + ε · median|x|, shape of ``values``: a positive weight (ε relative to the median,
    so a curvature weight stays scale-covariant); ``what`` names the quantity in errors."""
    from shaperep.geometry import curvature

    return curvature.regularised_abs(values, eps, what)


def face_shape_operators(mesh: Mesh, radius: int = 3,
                         frames: np.ndarray | None = None) -> np.ndarray:
    """Shape operator of every face in its tangent frame, (m, 2, 2) symmetric, in L⁻¹."""
    from shaperep.geometry import curvature

    return curvature.face_shape_operators(mesh, radius, frames)

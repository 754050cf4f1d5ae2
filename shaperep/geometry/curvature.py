"""Curvature estimates: Gaussian curvature per vertex, principal curvatures per vertex and face.

Regularisation is always *relative*: ε is a fraction of the median of the quantity it guards,
so a mesh scaled by β gets an ε scaled like the curvature itself and every curvature-derived
weight stays scale invariant.

Units: curvatures of a mesh in length unit L are in L⁻¹ (principal) or L⁻² (Gaussian).
"""

from __future__ import annotations

import warnings
import weakref

from shaperep import lazy
from shaperep.errors import MethodError
from shaperep.geometry.mesh import Mesh
from shaperep.geometry.operators import face_frames, voronoi_areas
from shaperep.geometry.repairs import boundary_loops

np = lazy.module("numpy")
igl = lazy.module("igl")

GAUSSIAN_ESTIMATORS = ("angle-defect", "quadric")
DEFAULT_EPS = 1e-2
DEFAULT_RADIUS = 3
ZERO_DEFECT = 1e-12  # radians: angle defects below this are round-off and set to 0


class CurvatureWarning(UserWarning):
    """A documented fallback in curvature regularisation (e.g. median |K| = 0)."""


def angle_defect_gaussian(mesh: Mesh) -> np.ndarray:
    """Pointwise Gaussian curvature K_i = (2π − Σθ) / a_i (π − Σθ on the boundary), shape (n,).

    a_i are the mixed Voronoi areas. Summed with the areas this satisfies Gauss–Bonnet exactly:
    Σ a_i K_i = 2π χ (closed) or 2π χ − Σ_boundary (geodesic curvature) for open meshes.
    """
    defect = np.asarray(igl.gaussian_curvature(mesh.vertices, mesh.faces), dtype=np.float64)
    loops = boundary_loops(mesh.faces)
    if loops:
        defect[np.concatenate(loops)] -= np.pi
    # Angle defects at round-off level (flat and developable regions) are exactly zero, so that
    # "K = 0 on a flat region" is decided reliably by :func:`regularised_abs`.
    defect[np.abs(defect) <= ZERO_DEFECT] = 0.0
    return defect / voronoi_areas(mesh)


#: principal_curvatures per mesh (by identity; freed with the mesh) and radius: an α search
#: builds a curvature metric 7–30 times on one mesh, and the quadric fit is α-independent
_PRINCIPAL: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def principal_curvatures(mesh: Mesh, radius: int = DEFAULT_RADIUS):
    """Per-vertex principal curvatures by quadric fitting (``igl.principal_curvature``).

    Returns (d1 (n, 3), d2 (n, 3), k1 (n,), k2 (n,)): directions and signed curvatures with
    k1 ≥ k2 (libigl's order: d1 is the maximal direction), read-only arrays computed once per
    (mesh, radius). ``radius`` is the fitting ring size in units of the average edge length.
    """
    cached = _PRINCIPAL.setdefault(mesh, {})
    if radius not in cached:
        arrays = _principal_curvatures(mesh, radius)
        for a in arrays:
            a.flags.writeable = False
        cached[radius] = arrays
    return cached[radius]


def _principal_curvatures(mesh: Mesh, radius: int):
    try:
        d1, d2, k1, k2, _ = igl.principal_curvature(mesh.vertices, mesh.faces, radius)
    except Exception as exc:
        raise MethodError(f"principal curvature fit failed ({exc})") from None
    k1, k2 = np.asarray(k1, dtype=np.float64), np.asarray(k2, dtype=np.float64)
    if not (np.all(np.isfinite(k1)) and np.all(np.isfinite(k2))):
        raise MethodError("principal curvature fit produced non-finite values")
    if not (k1.any() or k2.any()):
        # curved (an interior angle defect), yet the fit saw nothing: its rings are too small
        defect = np.abs(np.asarray(igl.gaussian_curvature(mesh.vertices, mesh.faces)))
        loops = boundary_loops(mesh.faces)
        if loops:
            defect[np.concatenate(loops)] = 0.0
        if defect.max() > ZERO_DEFECT:
            raise MethodError(
                f"the quadric fit of principal curvatures found no curvature at any of the "
                f"{mesh.n_vertices} vertices, although the surface is curved (angle defects "
                f"up to {float(defect.max()):.3g} rad): the mesh is too coarse for a quadric "
                "fit (each vertex needs a ring of ≥ 6 neighbours); use a finer mesh, the "
                "angle-defect curvature, or lbo")
    return np.asarray(d1), np.asarray(d2), k1, k2


def gaussian_curvature(mesh: Mesh, estimator: str = "angle-defect",
                       radius: int = DEFAULT_RADIUS) -> np.ndarray:
    """Gaussian curvature per vertex (n,), in L⁻², by ``angle-defect`` or ``quadric`` (κ1κ2)."""
    if estimator == "angle-defect":
        return angle_defect_gaussian(mesh)
    if estimator == "quadric":
        _, _, k1, k2 = principal_curvatures(mesh, radius)
        return k1 * k2
    raise MethodError(f"Gaussian curvature estimator must be one of {GAUSSIAN_ESTIMATORS}, "
                      f"got {estimator!r}")


def regularised_abs(values: np.ndarray, eps: float = DEFAULT_EPS,
                    what: str = "Gaussian curvature") -> np.ndarray:
    """|x| + ε·median|x|: a positive weight; ε = 0 is allowed only where no value is zero.

    ``what`` names the quantity in messages (e.g. ``"curvedness"``).

    Where more than half the values are zero (mostly flat meshes, e.g. a cube) the median is 0
    and would give no floor at all; the floor is then ε·mean|x| (with a warning). Values that
    are all zero (a flat or developable surface) have no curvature scale: that is an error.
    """
    if eps < 0:
        raise MethodError(f"ε must be ≥ 0, got {eps}")
    magnitude = np.abs(np.asarray(values, dtype=np.float64))
    if not np.all(np.isfinite(magnitude)):
        raise MethodError(f"{int((~np.isfinite(magnitude)).sum())} vertices have non-finite "
                          f"{what}")
    if not np.any(magnitude > 0):
        raise MethodError(f"{what} is zero at every vertex (flat or developable surface): "
                          f"a metric weighted by it is degenerate; use lbo")
    reference = float(np.median(magnitude))
    if reference == 0 and eps > 0:
        reference = float(magnitude.mean())
        warnings.warn(f"median |{what}| is 0 ({int((magnitude == 0).sum())} of "
                      f"{magnitude.size} vertices): ε is taken relative to the mean instead",
                      CurvatureWarning, stacklevel=2)
    weight = magnitude + eps * reference
    if not np.all(weight > 0):
        raise MethodError(
            f"{int((weight <= 0).sum())} vertices have zero {what} weight (zero on flat "
            f"regions with ε = {eps}): the mass matrix would be singular; use ε > 0"
        )
    return weight


def face_shape_operators(mesh: Mesh, radius: int = DEFAULT_RADIUS,
                         frames: np.ndarray | None = None) -> np.ndarray:
    """Shape operator of every face in its tangent frame, shape (m, 2, 2), symmetric, in L⁻¹.

    The vertex curvature tensors κ1 d1 d1ᵀ + κ2 d2 d2ᵀ (quadric fit) are averaged over the
    face's three corners and projected onto the face frame (``operators.face_frames``).
    """
    if frames is None:
        frames = face_frames(mesh)
    d1, d2, k1, k2 = principal_curvatures(mesh, radius)
    tensors = (k1[:, None, None] * d1[:, :, None] * d1[:, None, :]
               + k2[:, None, None] * d2[:, :, None] * d2[:, None, :])
    face_tensor = tensors[mesh.faces].mean(axis=1)  # (m, 3, 3)
    shape = np.einsum("mai,mab,mbj->mij", frames, face_tensor, frames)
    return 0.5 * (shape + np.transpose(shape, (0, 2, 1)))

"""Interpolated metric g_α = |K|^α g (Aflalo & Kimmel 2012), α ∈ [0, 1].

Conformal to g, so in 2-D the Dirichlet energy — the cotangent stiffness — is unchanged and
only the mass is reweighted: A_α = diag(a_i w_i^α) with w_i = |K_i| + ε·median|K|.
α = 0 is ``lbo``; α = 1 is ``scale-invariant``.

Discretisation variants (for the sensitivity study of docs/reproduction.md): ``factor=face``
uses one conformal factor per face (the mean of its corners' w, then ^α) instead of one per
vertex; ``mass=full`` uses the consistent P1 mass instead of the lumped Voronoi one.
"""

from shaperep import ALPHA, EPS, RADIUS, Method, Parameter, equals, intrinsic, scale_invariant
from shaperep.geometry.curvature import GAUSSIAN_ESTIMATORS, gaussian_curvature, regularised_abs
from shaperep.geometry.operators import CONFORMAL_MASS_KINDS, conformal_mass, cotan_stiffness

ESTIMATOR = Parameter("estimator", "angle-defect",
                      "Gaussian curvature: angle-defect / Voronoi area, or quadric κ1κ2",
                      choices=GAUSSIAN_ESTIMATORS)

FACTOR = Parameter("factor", "vertex", "conformal factor per vertex or per face",
                   choices=("vertex", "face"))
MASS = Parameter("mass", "lumped", "lumped Voronoi or full (consistent) mass",
                 choices=CONFORMAL_MASS_KINDS)


def operator(mesh, alpha, eps, estimator, radius, factor="vertex", mass="lumped"):
    weight = regularised_abs(gaussian_curvature(mesh, estimator, radius), eps)
    if factor == "face":
        face_weight = weight[mesh.faces].mean(axis=1) ** alpha
        return cotan_stiffness(mesh), conformal_mass(mesh, face_weights=face_weight, kind=mass)
    return cotan_stiffness(mesh), conformal_mass(mesh, vertex_weights=weight**alpha, kind=mass)


METHOD = Method(
    name="interpolated",
    description="interpolated metric |K|^α g between regular (α=0) and scale invariant (α=1)",
    operator=operator,
    parameters=(ALPHA, EPS, ESTIMATOR, RADIUS, FACTOR, MASS),
    label="optimal interpolated",
    colour="tab:red",
    properties=(equals("lbo", alpha=0.0), equals("scale-invariant", alpha=1.0),
                scale_invariant(alpha=1.0), intrinsic(estimator="angle-defect")),
    example={"alpha": 0.4},
)

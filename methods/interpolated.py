"""Interpolated metric g_α = |K|^α g (Aflalo & Kimmel 2012), α ∈ [0, 1].

Conformal to g, so in 2-D the Dirichlet energy — the cotangent stiffness — is unchanged and
only the mass is reweighted: A_α = diag(a_i w_i^α) with w_i = |K_i| + ε·median|K|.
α = 0 is ``lbo``; α = 1 is ``scale-invariant``.
"""

from shaperep.curvature import GAUSSIAN_ESTIMATORS, gaussian_curvature, regularised_abs
from shaperep.method import ALPHA, EPS, RADIUS, Method, Parameter
from shaperep.operators import conformal_mass, cotan_stiffness

ESTIMATOR = Parameter("estimator", "angle-defect",
                      "Gaussian curvature: angle-defect / Voronoi area, or quadric κ1κ2",
                      choices=GAUSSIAN_ESTIMATORS)


def operator(mesh, alpha, eps, estimator, radius):
    weight = regularised_abs(gaussian_curvature(mesh, estimator, radius), eps)
    return cotan_stiffness(mesh), conformal_mass(mesh, vertex_weights=weight**alpha)


METHOD = Method(
    name="interpolated",
    description="interpolated metric |K|^α g between regular (α=0) and scale invariant (α=1)",
    operator=operator,
    parameters=(ALPHA, EPS, ESTIMATOR, RADIUS),
)

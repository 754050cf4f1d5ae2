"""Scale-invariant metric g̃ = |K| g (Aflalo, Kimmel & Raviv 2013): ``interpolated`` at α = 1.

The mass becomes diag(a_i (|K_i| + ε·median|K|)); the cotangent stiffness is unchanged.
"""

from methods import interpolated
from shaperep.method import EPS, RADIUS, Method


def operator(mesh, eps, estimator, radius):
    return interpolated.operator(mesh, alpha=1.0, eps=eps, estimator=estimator, radius=radius)


METHOD = Method(
    name="scale-invariant",
    description="scale-invariant metric |K| g (conformal: same stiffness, curvature mass)",
    operator=operator,
    parameters=(EPS, interpolated.ESTIMATOR, RADIUS),
)

"""Scale-invariant metric g̃ = |K| g (Aflalo, Kimmel & Raviv 2013): ``interpolated`` at α = 1.

The mass becomes diag(a_i (|K_i| + ε·median|K|)); the cotangent stiffness is unchanged.
"""

from shaperep.methods import interpolated

from shaperep import EPS, RADIUS, Method, intrinsic, scale_invariant


def operator(mesh, eps, estimator, radius):
    return interpolated.operator(mesh, alpha=1.0, eps=eps, estimator=estimator, radius=radius)


METHOD = Method(
    name="scale-invariant",
    description="scale-invariant metric |K| g (conformal: same stiffness, curvature mass)",
    operator=operator,
    parameters=(EPS, interpolated.ESTIMATOR, RADIUS),
    label="scale invariant",
    colour="tab:green",
    properties=(scale_invariant(), intrinsic(estimator="angle-defect")),
)

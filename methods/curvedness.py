"""Conformal metric weighted by squared curvedness: g̃ = (C² + ε)^α g, C² = (κ1² + κ2²)/2.

Koenderink's curvedness C measures how strongly a point bends, whatever the sign of K; unlike
|K| = |κ1 κ2| it does not vanish on cylinders (thin limbs, parabolic regions). Like |K| it scales
as length⁻², so α = 1 is scale invariant. Principal curvatures come from libigl's quadric fit.
This is the extra metric of docs/reproduction.md (and the README's example of adding one).
"""

from shaperep import ALPHA, EPS, RADIUS, Method, equals, scale_invariant
from shaperep.geometry.curvature import principal_curvatures, regularised_abs
from shaperep.geometry.operators import conformal_mass, cotan_stiffness


def operator(mesh, alpha, eps, radius):
    _, _, k1, k2 = principal_curvatures(mesh, radius)
    weight = regularised_abs((k1**2 + k2**2) / 2, eps, "curvedness")
    return cotan_stiffness(mesh), conformal_mass(mesh, vertex_weights=weight**alpha)


METHOD = Method(
    name="curvedness",
    description="conformal metric (C² + ε)^α g, C² = (κ1² + κ2²)/2 from a quadric fit",
    operator=operator,
    parameters=(ALPHA, EPS, RADIUS),
    label="curvedness (κ1²+κ2²)/2",
    colour="tab:orange",
    properties=(equals("lbo", alpha=0.0), scale_invariant(alpha=1.0)),
    example={"alpha": 0.4},
)

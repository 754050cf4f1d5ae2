"""Regular Laplace–Beltrami operator: cotangent stiffness, lumped Voronoi mass (W φ = λ A φ)."""

from shaperep import Method, Parameter, intrinsic
from shaperep.geometry.operators import MASS_TYPES, cotan_stiffness, mass_matrix


def operator(mesh, mass):
    return cotan_stiffness(mesh), mass_matrix(mesh, mass)


METHOD = Method(
    name="lbo",
    description="regular metric g: cotangent stiffness with lumped Voronoi mass",
    operator=operator,
    parameters=(
        Parameter("mass", "voronoi", "mass matrix: lumped voronoi, lumped barycentric or full",
                  choices=MASS_TYPES),
    ),
    label="LBO (regular)",
    colour="tab:blue",
    properties=(intrinsic(),),
)

"""Regular LBO with the consistent (unlumped) P1 mass: W φ = λ M φ with
M = Σ_f a_f/12 [[2,1,1],[1,2,1],[1,1,2]].

The same cotangent stiffness as ``lbo``, the Galerkin mass instead of the lumped Voronoi one,
so every table shows what the lumping choice does. The mass is not diagonal: the eigen engines
use their generalised path for it.
"""

from shaperep import Method, intrinsic
from shaperep.geometry.operators import cotan_stiffness, mass_matrix


def operator(mesh):
    return cotan_stiffness(mesh), mass_matrix(mesh, "full")


METHOD = Method(
    name="lbo-full-mass",
    description="regular metric g: cotangent stiffness with the consistent (full) P1 mass",
    operator=operator,
    label="LBO, full mass",
    colour="navy",
    properties=(intrinsic(),),
)

"""Graph Laplacian: connectivity only (Karni & Gotsman 2000).

Under the ``paper`` conventions it is the random-walk (Tutte) Laplacian with unit-length
columns and c = Φᵀx, which is how the paper's printed numbers were obtained
(docs/reproduction.md).
"""

from shaperep import Method, Parameter, defaults, intrinsic, scale_invariant
from shaperep.geometry.operators import GRAPH_VARIANTS, graph_laplacian


def operator(mesh, variant):
    return graph_laplacian(mesh, variant)


METHOD = Method(
    name="graph-laplacian",
    description="graph Laplacian of the connectivity (geometry ignored)",
    operator=operator,
    parameters=(
        Parameter("variant", "combinatorial",
                  "combinatorial D−A (identity mass), random-walk (D−A)φ=λDφ, or symmetric",
                  choices=GRAPH_VARIANTS),
    ),
    label="graph Laplacian",
    colour="tab:gray",
    conventions={"paper": defaults(projection="unit-columns", variant="random-walk")},
    properties=(scale_invariant(), intrinsic()),
)

"""Graph Laplacian: connectivity only (Karni & Gotsman 2000)."""

from shaperep.method import Method, Parameter
from shaperep.operators import GRAPH_VARIANTS, graph_laplacian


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
)

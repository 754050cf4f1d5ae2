"""Hamiltonian H = W + A·diag(v), v ≥ 0 tuned (Choukroun, Shtern, Bronstein & Kimmel, IEEE TVCG
2018; issue 12).

The potential v = (4πk / area) Σ_{j≤m} γ_j χ_j lives in the span of m smooth bumps χ_j ≥ 0 (a
partition of unity of m geodesic parts, :mod:`shaperep.fitting.partition`), γ_j ∈ [0,
``gamma_max``], so v ≥ 0 by construction; 4πk/area is Weyl's estimate of λ_k, so γ is in units of
the truncation eigenvalue. m parameters, tuned like ``tuned-conformal``
(:mod:`shaperep.fitting.tuning`). v = 0 is ``lbo``; the mass stays the Voronoi areas.
"""

from shaperep import Method, Parameter, defaults, equals, intrinsic, lazy
from shaperep.fitting.fit_scores import TUNED_SCORES
from shaperep.geometry.operators import cotan_stiffness, mass_matrix
from shaperep.plugin import MAX_VERTICES, decline_above

np = lazy.module("numpy")  # imported when an operator runs, not when methods are listed

M = Parameter("m", 20, "number of smooth bumps χ_j spanning v (at most n/20)", low=1,
              high=200)
GAMMA_MAX = Parameter("gamma_max", 2.0, "bound on γ_j (units of Weyl's λ_k)", low=0.0,
                      high=100.0)
MAX_SOLVES = Parameter("max_solves", 6,
                       "cap on full eigen solves (k + k/2 pairs each) of one fit",
                       low=1, high=100)


def operator(mesh, m, gamma_max, max_solves, max_vertices):
    """Before fitting (v = 0): the regular LBO."""
    return cotan_stiffness(mesh), mass_matrix(mesh, "voronoi")


def fit(context):
    from shaperep.fitting.fitted import fit_family  # the fitting stack (SciPy's optimisers)
    from shaperep.fitting.tuning import hamiltonian  # loads when a fit runs, not at listing

    p = context.params
    m = max(1, min(int(p["m"]), len(context.mesh.vertices) // 20))
    family = hamiltonian(context.mesh, context.k, m, gamma_max=p["gamma_max"],
                         solve=context.solve)
    return fit_family(context, family, np.zeros(family.n_params), int(p["max_solves"]))


METHOD = Method(
    name="hamiltonian",
    description="Hamiltonian W + A diag(v), v ≥ 0 in a span of m bumps, tuned to the score at k",
    operator=operator,
    fit=fit,
    fits=tuple(TUNED_SCORES),
    parameters=(M, GAMMA_MAX, MAX_SOLVES, MAX_VERTICES),
    skip=decline_above,
    label="Hamiltonian (tuned)",
    colour="darkorange",
    conventions={"principled": defaults(projection="area-optimal")},
    properties=(equals("lbo"), intrinsic()),
    example={"m": 4, "max_solves": 3},
)

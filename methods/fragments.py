"""Fragment basis: one interpolated-metric basis per part of the surface, blended by a smooth
partition of unity (the paper's unshown second idea; issue 12).

The surface is cut into P parts (spectral clustering on low LBO eigenfunctions, or geodesic
Voronoi cells), each part's support gets its own basis of the interpolated metric |K|^α_p g
(α_p searched per part: α_p = 0 is the regular LBO, 1 the scale-invariant metric), the
functions χ_p φ_j^(p) are blended by the partition of unity χ (no seams), and the budget k is
shared by a greedy marginal-error rule refined by exchanges
(:mod:`shaperep.fitting.fragments`). The union is not orthogonal: the basis is
re-orthonormalised in the inner product of the request's measure — the original Voronoi areas
for the area measures (the projection is then the **area-optimal least squares**), the
identity for ``frobenius``/``sum-squared`` (the paper's measure: Euclidean least squares, the
``metric`` projection of ``paper``) — so the fit makes small the score the row reports.
n_params = 2P − 1 (α per part and the split of k); ``info["parts"]`` lists per part its
vertices, k, α and error share.
"""

from shaperep import EPS, Method, Parameter, defaults
from shaperep.fitting.fit_scores import FRAGMENT_SCORES
from shaperep.plugin import MAX_VERTICES, decline_above

PARTS = Parameter("parts", 12, "number of parts P (at most n/50 and k/8)", low=1, high=64)
WIDTH = Parameter("width", 0.4, "blend half-width, fraction of √(area / P)",
                  low=0.0, high=1.0)
#: shaperep.fitting.partition.PARTITION_METHODS, written out so that listing the methods does
#: not import the fitting stack (tests/test_startup.py checks that the two agree).
PARTITION = Parameter("partition", "spectral", "how the surface is cut",
                      choices=("spectral", "geodesic"))
#: the per-part α search's cost (each value one local solve per part; docs/benchmark.md sizes
#: the real35 benchmark with them)
ALPHA_GRID = Parameter("alpha_grid", 6, "α_p values per part in the grid search, equispaced in "
                       "[0, 1] (then ± half a step around the best)", low=2, high=21)
ALPHA_SWEEPS = Parameter("alpha_sweeps", 1, "coordinate sweeps α_p ± 0.1 on the exact joint "
                         "error after the grid search", low=0, high=5)


def fit(context):
    from shaperep.fitting.fitted import fit_fragments  # loads when a fit runs, not at listing

    p = context.params
    return fit_fragments(context, int(p["parts"]), p["width"], p["partition"], p["eps"],
                         alpha_grid=int(p["alpha_grid"]), alpha_sweeps=int(p["alpha_sweeps"]))


METHOD = Method(
    name="fragments",
    description="fragment basis: a per-part interpolated basis (own α) blended by a partition "
                "of unity",
    operator=None,
    fit=fit,
    fits=FRAGMENT_SCORES,
    parameters=(PARTS, WIDTH, PARTITION, EPS, ALPHA_GRID, ALPHA_SWEEPS, MAX_VERTICES),
    skip=decline_above,
    label="fragments",
    colour="purple",
    conventions={"principled": defaults(projection="area-optimal"),
                 "paper": defaults(projection="metric")},
    example={"parts": 2},
)

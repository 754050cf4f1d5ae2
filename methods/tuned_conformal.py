"""Tuned conformal metric g̃ = e^{2u} g, u = (α/2) log(|K| + ε) + Σ_{j≤m} β_j ψ_j (issue 12).

ψ_j are the first m non-constant LBO eigenfunctions (scaled to max |ψ_j| = 1); θ = (α, β) —
m + 1 parameters — is tuned to minimise the request's score at k, with exact gradients through
the eigenpairs (Rayleigh–Ritz in the anchor's k + k/2 eigenvectors) and a trust-region
L-BFGS-B (:mod:`shaperep.fitting.tuning`). β = 0 is ``interpolated`` at α; the fit starts from the
interpolated metric's α* at k (``start=search``, the package's α search) or from the given α.
Conformal in 2-D: the cotangent stiffness is unchanged and only the mass moves. ``max_solves``
caps the full eigen solves of one fit (each of k + k/2 pairs), after the α search's.
"""

from shaperep import ALPHA, EPS, Method, Parameter, defaults, equals, intrinsic, lazy
from shaperep.fitting.fit_scores import TUNED_SCORES
from shaperep.geometry.curvature import gaussian_curvature, regularised_abs
from shaperep.geometry.operators import conformal_mass, cotan_stiffness
from shaperep.plugin import MAX_VERTICES, decline_above

np = lazy.module("numpy")  # imported when an operator runs, not when methods are listed

M = Parameter("m", 20, "number of LBO eigenfunctions ψ_j in u (at most n/4)",
              low=0, high=200)
BETA_MAX = Parameter("beta_max", 1.5, "bound on |β_j|", low=0.0, high=10.0)
START = Parameter("start", "search", "start α: the interpolated metric's α* at k (search) or "
                  "the given alpha", choices=("search", "given"))
MAX_SOLVES = Parameter("max_solves", 6,
                       "cap on full eigen solves (k + k/2 pairs each) of one fit",
                       low=1, high=100)


def operator(mesh, alpha, eps, m, beta_max, start, max_solves, max_vertices):
    """Before fitting (β = 0): the interpolated metric at α."""
    weight = regularised_abs(gaussian_curvature(mesh), eps)
    return cotan_stiffness(mesh), conformal_mass(mesh, vertex_weights=weight**alpha)


def fit(context):
    from shaperep.fitting.fitted import fit_family, start_alpha  # the fitting stack loads
    from shaperep.fitting.tuning import tuned_conformal  # when a fit runs, not at listing

    p = context.params
    m = min(int(p["m"]), len(context.mesh.vertices) // 4)  # ψ_j must be resolved on the mesh
    family = tuned_conformal(context.mesh, m, eps=p["eps"], beta_max=p["beta_max"],
                             solve=context.solve)
    alpha = p["alpha"] if p["start"] == "given" else start_alpha(context, family)
    return fit_family(context, family, np.r_[alpha, np.zeros(m)], int(p["max_solves"]))


METHOD = Method(
    name="tuned-conformal",
    description="conformal metric e^{2u} g, u = α/2 log|K| + Σ β_j ψ_j, tuned to the score at k",
    operator=operator,
    fit=fit,
    fits=tuple(TUNED_SCORES),
    parameters=(ALPHA, EPS, M, BETA_MAX, START, MAX_SOLVES, MAX_VERTICES),
    skip=decline_above,
    label="tuned conformal",
    colour="darkgreen",
    conventions={"principled": defaults(projection="area-optimal")},
    properties=(equals("lbo", alpha=0.0), intrinsic()),
    example={"alpha": 0.4, "m": 4, "max_solves": 3, "start": "given"},
)

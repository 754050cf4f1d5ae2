"""Orthogonalized Fourier polynomials (Maggioli, Melzi, Ovsjanikov, Bronstein, Rodolà,
"Orthogonalized Fourier Polynomials for Signal Approximation and Transfer", Computer Graphics
Forum 40(2), 2021): the first K LBO eigenfunctions and their pointwise products φ_i φ_j
(1 ≤ i ≤ j ≤ K), orthonormalised in the Voronoi mass by Gram–Schmidt in the authors' order,
dropping a product whose remainder has relative norm below ``threshold``
(:mod:`shaperep.spectral.ofp`).

At basis size k, K is the smallest for which k functions survive (K + 1 + K(K+1)/2 ≥ k before
drops) and the first k are kept, so OFP is compared with every other basis at equal k. The
basis is not an eigenbasis; it is orthonormal in the regular areas (metric = area-optimal
projection). Nothing is fitted to the coordinates: n_params = 0.
"""

from shaperep import Method, Parameter, defaults

#: the authors' threshold (spectral/ofp.py's THRESHOLD; tests/test_ofp.py checks they agree)
DEFAULT_THRESHOLD = 1e-2

THRESHOLD = Parameter("threshold", DEFAULT_THRESHOLD,
                      "drop a product whose remainder has relative M-norm below this",
                      low=1e-12, high=0.5)


def fit(context):
    from shaperep.fitting.fitted import fit_ofp  # the fitting stack loads when a fit runs

    return fit_ofp(context, float(context.params["threshold"]))


METHOD = Method(
    name="ofp",
    description="orthogonalized Fourier polynomials: LBO eigenfunctions and their products, "
                "orthonormalised (Maggioli et al. 2021)",
    operator=None,
    fit=fit,
    parameters=(THRESHOLD,),
    label="OFP (eigen-products)",
    colour="tab:olive",
    conventions={"principled": defaults(projection="area-optimal"),
                 "paper": defaults(projection="area-optimal")},
)

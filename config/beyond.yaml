# Beyond the paper (docs/beyond.md): the per-shape fitted bases on the paper's three shapes
# and the gallop, added to the default run. An overlay, merged on top of config/config.yaml:
#
#   snakemake --cores 2 --configfile config/config.yaml config/beyond.yaml
#
# (Snakemake merges the files in order; a list here replaces the default's list.) Each fit
# runs for minutes at k = 500 (tuned-conformal on the centaur ≈ 7 min of one core), so the
# default config leaves them out to stay within its 10-minute goal (docs/performance.md).
methods:
  # fitted to each shape at its k; n_params in every row
  fragments: {params: {parts: 12, width: 0.4}}
  tuned-conformal: {alpha: 0.4, params: {m: 20, max_solves: 6}}
  hamiltonian: {params: {m: 20, max_solves: 6}}

gallop:
  methods: [interpolated, graph-laplacian, fragments, tuned-conformal, hamiltonian]

figures:
  # the best global α beside the fitted bases (with the fragments' partition)
  beyond-horse:
    mesh: horse
    title: "Beyond: horse"
    panels: [interpolated, fragments, tuned-conformal, hamiltonian]
  beyond-armadillo:
    mesh: armadillo
    title: "Beyond: armadillo"
    panels: [interpolated, fragments, tuned-conformal, hamiltonian]
  beyond-centaur:
    mesh: centaur
    title: "Beyond: centaur"
    panels: [interpolated, fragments, tuned-conformal, hamiltonian]

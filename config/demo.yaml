# Demo: procedural shapes only (offline, built in code), small instances of every view and
# method family of the full config (docs/performance.md, "The demo"):
# bumpy-sphere level 3 (642 V) and barbell level 1 (946 V), k_max = 100.
# Same structure as config/config.yaml (validated by workflow/schemas/config.schema.yaml).
conventions: principled
solver: null
measures: [area, frobenius]
projections: [area-optimal]
meshes:
  bumpy-sphere:
    source: "procedural:bumpy-sphere:3"
    k: 100
    close_holes: false
    view: {elev: 20, azim: -60, vertical_axis: z}
  barbell:
    source: "procedural:barbell:1"
    k: 100
    close_holes: false
    view: {elev: 10, azim: -60, vertical_axis: z}
methods:
  graph-laplacian: {}
  lbo: {}
  scale-invariant: {}
  interpolated: {alpha: auto}
  equi-affine: {alpha: 0.3}
  # a variant: another key for a registry method with other params
  interpolated-quadric: {method: interpolated, params: {estimator: quadric}, alpha: 0.4}
  robust-lbo: {}        # Sharp & Crane 2020, through robust-laplacian
  lbo-full-mass: {}     # the consistent P1 mass
  # beyond the paper (docs/beyond.md), small and fast here: fitted to each shape at k
  fragments: {params: {parts: 4, alpha_grid: 3, alpha_sweeps: 0}}   # the benchmark's cheaper α_p search
  tuned-conformal: {params: {m: 5, max_solves: 3}}
  hamiltonian: {params: {m: 6, max_solves: 3}}
alpha_search: {xtol: 0.05}
mse_vs_k: [10, 25, 50, 75, 100]
# A small collection for the leaderboard: procedural shapes at two sizes and noise levels
# (procedural:NAME:LEVEL:NOISE, noise in mean edge lengths); k is 6 % of the vertex count.
collections:
  shapes:
    meshes: ["procedural:bumpy-sphere:2", "procedural:bumpy-sphere:3:0.05",
             "procedural:barbell:1:0.1"]
    k: {fraction: 0.06, min: 10, max: 40}
    methods: [graph-laplacian, lbo, scale-invariant, interpolated, equi-affine]
rate_distortion: {bits: [3, 4, 6, 8, 10, 12], band: 16}
invariance: {k: 20}
paper: []
figures:
  fig1:
    mesh: bumpy-sphere
    title: "Graph Laplacian vs LBO"
    panels: [graph-laplacian, lbo]
  fig3:
    mesh: bumpy-sphere
    title: "Error vs α"
    panels: ["curve:interpolated"]
  fig6:
    mesh: barbell
    title: "Barbell: GL, LBO, α curve, optimal interpolated"
    panels: [graph-laplacian, lbo, "curve:interpolated", interpolated]
  beyond:
    mesh: barbell
    title: "Barbell: best global α, fragments (with their parts), tuned"
    panels: [interpolated, fragments, tuned-conformal, hamiltonian]
# A small sweep (`snakemake sensitivity --cores 2 --configfile config/demo.yaml`); with no
# paper numbers, its figure shows values relative to the first (reference) setting.
sensitivity:
  methods:
    interpolated-eps1e-1: {method: interpolated, params: {eps: 0.1}}
  quantities:
    - {mesh: bumpy-sphere, method: lbo}
    - {mesh: bumpy-sphere, method: interpolated, alpha: 0.4}
  choices:
    curvature:
      methods: [interpolated]
      settings: {"|K| angle defect": {}, "|κ1κ2| quadric": {method: interpolated-quadric}}
    ε:
      methods: [interpolated]
      settings: {"1e-2": {}, "1e-1": {method: interpolated-eps1e-1}}
    projection:
      settings: {metric: {}, area-optimal: {projection: area-optimal}}
    normalisation:
      settings: {none: {}, unit area: {normalisation: area}}

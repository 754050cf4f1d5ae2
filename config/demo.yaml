# Demo: procedural shapes only (offline, built in code), about a minute on 2 cores:
# bumpy-sphere level 4 (2562 V) and barbell level 2 (3810 V), k_max = 100.
# Same structure as config/config.yaml (validated by workflow/schemas/config.schema.yaml).
conventions: principled
eps: 0.01
solver: null
measures: [area, frobenius]
projections: [area-optimal]
meshes:
  bumpy-sphere:
    source: "procedural:bumpy-sphere:4"
    k: 100
    close_holes: false
    view: {elev: 20, azim: -60, vertical_axis: z}
  barbell:
    source: "procedural:barbell:2"
    k: 100
    close_holes: false
    view: {elev: 10, azim: -60, vertical_axis: z}
methods:
  graph-laplacian: {}
  lbo: {}
  scale-invariant: {}
  interpolated: {alpha: auto}
  equi-affine: {alpha: 0.3}
alpha_search: {grid: 5, xtol: 0.05, measure: null, projection: null}
mse_vs_k: [10, 25, 50, 75, 100]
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

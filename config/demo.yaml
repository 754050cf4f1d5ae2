# Demo: procedural shapes only (offline, built in code), < 2 minutes on 2 cores.
# Same structure as config/config.yaml (validated by workflow/schemas/config.schema.yaml).
conventions: principled
eps: 0.01
solver: null
measures: [area, frobenius]
projections: [area-optimal]
meshes:
  bumpy-sphere:
    source: "procedural:bumpy-sphere:4"
    k: 50
    close_holes: false
    view: {elev: 20, azim: -60, vertical_axis: z}
  barbell:
    source: "procedural:barbell:1"
    k: 50
    close_holes: false
    view: {elev: 10, azim: -60, vertical_axis: z}
methods:
  graph-laplacian: {}
  lbo: {}
  scale-invariant: {}
  interpolated: {alpha: auto}
  equi-affine: {alpha: 0.3}
alpha_search: {grid: 5, xtol: 0.05, measure: null, projection: null}
mse_vs_k: [5, 10, 20, 30, 40, 50]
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

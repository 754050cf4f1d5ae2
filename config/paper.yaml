# The paper and nothing else: Aflalo & Kimmel 2012's five metrics on its shapes (horse,
# armadillo, centaur, the horse gallop), its table and Figs 1–8 — the timed reproduction of
# docs/performance.md (`snakemake --cores 2 --configfile config/paper.yaml`, ≈ 3 min).
# config/config.yaml is this plus everything beyond the paper (the field's other bases, the
# curvedness metric, the fitted methods, rate–distortion and invariance views).
# Needs the real meshes: SHAPEREP_MESH_DIR (a mirror, e.g. ../shared/meshes) or
# SHAPEREP_ALLOW_DOWNLOAD=1. Validated by workflow/schemas/config.schema.yaml.
conventions: paper
solver: null
measures: [area]
projections: [area-optimal]

meshes:
  horse:
    source: horse_ref
    k: 300
    mse_vs_k: [10, 25, 50, 100, 150, 200, 300]
    close_holes: true
    view: {elev: 5, azim: -90, vertical_axis: y}
  armadillo:
    source: armadillo_10002v
    k: 500
    close_holes: false
    alpha: {equi-affine: 0.3}
    view: {elev: 10, azim: 70, vertical_axis: z}
  centaur:
    source: centaur0
    k: 500
    close_holes: false
    alpha: {equi-affine: 0.3}
    view: {elev: 10, azim: -60, vertical_axis: z}

methods:
  graph-laplacian: {}
  lbo: {}
  scale-invariant: {}
  interpolated: {alpha: auto}
  equi-affine: {alpha: auto}

alpha_search:
  xtol: 0.01

mse_vs_k: [10, 25, 50, 100, 150, 200, 300, 400, 500]

gallop:
  reference: horse
  k: 300
  close_holes: true
  methods: [interpolated, graph-laplacian]
  poses: [horse_gallop_01, horse_gallop_02, horse_gallop_03, horse_gallop_04,
          horse_gallop_05, horse_gallop_06, horse_gallop_07, horse_gallop_08,
          horse_gallop_09, horse_gallop_10, horse_gallop_11, horse_gallop_12,
          horse_gallop_13, horse_gallop_14, horse_gallop_15, horse_gallop_16,
          horse_gallop_17, horse_gallop_18, horse_gallop_19, horse_gallop_20,
          horse_gallop_21, horse_gallop_22, horse_gallop_23, horse_gallop_24]
  show: [horse_gallop_01, horse_gallop_07, horse_gallop_13, horse_gallop_19]

paper:
  - {mesh: horse, method: graph-laplacian, k: 300, mse: 0.8017}
  - {mesh: horse, method: lbo, k: 300, mse: 0.607}
  - {mesh: horse, method: scale-invariant, k: 300, mse: 0.8677}
  - {mesh: horse, method: interpolated, k: 300, mse: 0.3654, alpha: 0.4}
  - {mesh: horse, method: equi-affine, k: 300, mse: 0.6494, alpha: 0.3}
  - {mesh: armadillo, method: graph-laplacian, k: 500, mse: 115}
  - {mesh: armadillo, method: lbo, k: 500, mse: 51}
  - {mesh: armadillo, method: interpolated, k: 500, mse: 38, alpha: 0.47}
  - {mesh: centaur, method: graph-laplacian, k: 500, mse: 197.4}
  - {mesh: centaur, method: lbo, k: 500, mse: 91.66}
  - {mesh: centaur, method: interpolated, k: 500, mse: 59.8, alpha: 0.015}
  - {mesh: gallop, method: interpolated, k: 300, mse: 0.33}
  - {mesh: gallop, method: graph-laplacian, k: 300, mse: 0.83}

figures:
  fig1: {mesh: horse, title: "Fig 1: graph Laplacian vs LBO", panels: [graph-laplacian, lbo]}
  fig2: {mesh: horse, title: "Fig 2: scale-invariant metric", panels: [scale-invariant]}
  fig3:
    mesh: horse
    title: "Fig 3: error vs α"
    panels: ["curve:interpolated", "curve:equi-affine"]
  fig4: {mesh: horse, title: "Fig 4: optimal interpolated metric", panels: [interpolated]}
  fig5: {mesh: horse, title: "Fig 5: equi-affine interpolated metric", panels: [equi-affine]}
  fig6:
    mesh: armadillo
    title: "Fig 6: armadillo"
    panels: [graph-laplacian, lbo, "curve:interpolated", interpolated]
  fig7:
    mesh: centaur
    title: "Fig 7: centaur"
    panels: [graph-laplacian, lbo, "curve:interpolated", interpolated]

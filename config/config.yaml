# The paper reproduction: Aflalo & Kimmel 2012 (horse, armadillo, centaur, the horse gallop).
# Needs the real meshes: set SHAPEREP_MESH_DIR to a mirror (e.g. ../shared/meshes) or allow
# downloads (SHAPEREP_ALLOW_DOWNLOAD=1). Validated by workflow/schemas/config.schema.yaml.

# shaperep.conventions bundle: "paper" = the paper's measure (‖X−X̂‖_F), random-walk graph
# Laplacian with unit columns; every table also reports the extra measures/projections below.
conventions: paper
# ε (curvature regularisation, a fraction of the median |K|) is each method's own `eps`
# parameter: 0.01 by default, the paper's; a method entry may set params: {eps: …}
solver: null         # eigen solver (null: the package default)
k_policy: keep       # k cutting an eigenvalue cluster: keep (mark the rows), extend or shrink
measures: [area]                 # reported besides the convention's measure
projections: [area-optimal]      # reported besides the convention's projection

meshes:
  horse:
    source: horse_ref
    k: 300
    mse_vs_k: [10, 25, 50, 100, 150, 200, 300]
    close_holes: true    # the paper's closed 8431 V / 16858 F horse
    view: {elev: 5, azim: -90, vertical_axis: y}     # side view, head right
  armadillo:
    source: armadillo_10002v
    k: 500
    close_holes: false
    alpha: {equi-affine: 0.3}      # fixed α here: the α search is run on the horse only
    view: {elev: 10, azim: 70, vertical_axis: z}     # front, slightly turned
  centaur:
    source: centaur0
    k: 500
    close_holes: false
    alpha: {equi-affine: 0.3}
    view: {elev: 10, azim: -60, vertical_axis: z}    # three-quarter front

# {key: {method, params, alpha}}: `method` (default: the key) is the registry method, so a
# variant is e.g. `interpolated-quadric: {method: interpolated, params: {estimator: quadric}}`.
methods:
  graph-laplacian: {}
  lbo: {}
  scale-invariant: {}
  interpolated: {alpha: auto}      # |K|: the paper's stated metric
  equi-affine: {alpha: auto}
  curvedness: {alpha: auto}        # (κ1²+κ2²)/2 (igl quadric, radius 3): not in the paper
  robust-lbo: {}                   # the field's other bases, beside the paper's
  lbo-full-mass: {}
  # beyond the paper, the per-shape fits (fragments, tuned-conformal, hamiltonian: minutes
  # each at k = 500) are the overlay config/beyond.yaml (docs/beyond.md)
  ofp: {}                          # Maggioli et al. 2021: eigen-products, orthonormalised
  learned-conformal: {}            # weights learned on real35's training half, frozen

# Methods reported beside the paper's rows of another method in paper_comparison.csv
# (method = curvedness, compares_to = interpolated, paper = the paper's interpolated number).
beside_paper: {curvedness: interpolated}

alpha_search:
  xtol: 0.01           # tolerance in α (each method's own measure and projection)

mse_vs_k: [10, 25, 50, 100, 150, 200, 300, 400, 500]

# The real-mesh benchmark (35 meshes, hours on 2 cores) is its own config:
# `snakemake --cores 2 --configfile config/benchmark.yaml` (docs/benchmark.md). It is not part
# of this default run, whose cost goal is minutes (docs/performance.md).

# Views beside the paper: spectral compression (bits per coefficient) and invariance (k pairs;
# the horse's isometry row compares it with a gallop pose of the same connectivity).
# draco_bits: Draco's quantisation levels on the same figure (needs the codec extra, DracoPy)
rate_distortion: {bits: [3, 4, 5, 6, 8, 10, 12], band: 16, draco_bits: [8, 10, 12, 14, 16]}
invariance:
  k: 50
  poses: {horse: horse_gallop_07}

gallop:
  reference: horse     # one basis per method, from this entry of `meshes`
  k: 300
  close_holes: true
  methods: [interpolated, graph-laplacian]     # config/beyond.yaml adds the fitted bases
  poses: [horse_gallop_01, horse_gallop_02, horse_gallop_03, horse_gallop_04,
          horse_gallop_05, horse_gallop_06, horse_gallop_07, horse_gallop_08,
          horse_gallop_09, horse_gallop_10, horse_gallop_11, horse_gallop_12,
          horse_gallop_13, horse_gallop_14, horse_gallop_15, horse_gallop_16,
          horse_gallop_17, horse_gallop_18, horse_gallop_19, horse_gallop_20,
          horse_gallop_21, horse_gallop_22, horse_gallop_23, horse_gallop_24]
  show: [horse_gallop_01, horse_gallop_07, horse_gallop_13, horse_gallop_19]

# Every number the paper reports (its measure: the conventions' measure), for
# results/tables/paper_comparison.csv.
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
    panels: ["curve:interpolated+curvedness", "curve:equi-affine"]
  fig4:
    mesh: horse
    title: "Fig 4: optimal interpolated metric (and curvedness)"
    panels: [interpolated, curvedness]
  fig5: {mesh: horse, title: "Fig 5: equi-affine interpolated metric", panels: [equi-affine]}
  fig6:
    mesh: armadillo
    title: "Fig 6: armadillo"
    panels: [graph-laplacian, lbo, "curve:interpolated+curvedness", interpolated, curvedness]
  fig7:
    mesh: centaur
    title: "Fig 7: centaur"
    panels: [graph-laplacian, lbo, "curve:interpolated+curvedness", interpolated, curvedness]

# Sensitivity sweep (not part of `all`): `snakemake --cores 2 sensitivity` →
# results/tables/sensitivity.csv and results/figures/sensitivity.png. Every quantity is one of
# the paper's numbers at the paper's α; every choice changes one thing from the paper's setting
# (its first setting, {}), the same for every shape. Bases come from the ordinary `basis` rule
# (a mesh of `meshes` or below, a method key of `methods` or a variant below, α of the quantity).
sensitivity:
  meshes:
    horse-open: {source: horse_ref, k: 300, close_holes: false}   # the file's two holes kept
  methods:   # same form as `methods` (`method` required); used by the sweep only
    lbo-barycentric: {method: lbo, params: {mass: barycentric}}
    interpolated-quadric: {method: interpolated, params: {estimator: quadric}}
    interpolated-eps1e-3: {method: interpolated, params: {eps: 0.001}}
    interpolated-eps1e-1: {method: interpolated, params: {eps: 0.1}}
    interpolated-face: {method: interpolated, params: {factor: face}}
    interpolated-fullmass: {method: interpolated, params: {mass: full}}
  quantities:
    - {mesh: horse, method: graph-laplacian}
    - {mesh: horse, method: lbo}
    - {mesh: horse, method: scale-invariant}
    - {mesh: horse, method: interpolated, alpha: 0.4}
    - {mesh: armadillo, method: graph-laplacian}
    - {mesh: armadillo, method: lbo}
    - {mesh: armadillo, method: interpolated, alpha: 0.47}
    - {mesh: centaur, method: graph-laplacian}
    - {mesh: centaur, method: lbo}
    - {mesh: centaur, method: interpolated, alpha: 0.015}
    - {mesh: centaur, method: interpolated, alpha: 0.47}
  choices:
    mesh version:
      meshes: [horse]
      settings: {closed: {}, open: {mesh: horse-open}}
    mass matrix:
      methods: [lbo]
      settings: {voronoi: {}, barycentric: {method: lbo-barycentric}}
    curvature:
      methods: [interpolated]
      settings:
        "|K| angle defect": {}
        "|κ1κ2| quadric": {method: interpolated-quadric}
        "(κ1²+κ2²)/2": {method: curvedness}
    ε:
      methods: [interpolated]
      settings:
        "1e-2": {}
        "1e-3": {method: interpolated-eps1e-3}
        "1e-1": {method: interpolated-eps1e-1}
    conformal factor:
      methods: [interpolated]
      settings: {per vertex: {}, per face: {method: interpolated-face}}
    interpolated mass:
      methods: [interpolated]
      settings: {lumped: {}, full: {method: interpolated-fullmass}}
    projection:
      settings: {paper: {}, area-optimal: {projection: area-optimal}}
    normalisation:
      settings: {none: {}, unit area: {normalisation: area}}

# The real-mesh benchmark (issue 21, part 1; docs/benchmark.md): the 35 meshes of
# ../shared/meshes/collection (registry names; SHAPEREP_MESH_DIR=../shared/meshes, or
# SHAPEREP_ALLOW_DOWNLOAD=1 to fetch them by URL with the sha256 check), every registered method,
# three k levels per mesh (1 %, 3 %, 10 % of n within [20, 100]: one basis at the largest, the
# others its prefixes), both measures, every projection (each method is ranked in its best one),
# the α searched at the largest level. Run: snakemake --cores 2 --configfile config/benchmark.yaml
# Validated by workflow/schemas/config.schema.yaml; results under results/benchmark/.
# Sized for the cost goal (≤ 30 min cold on 2 cores; docs/benchmark.md, "Cost of the whole
# benchmark", measured per job): k capped at 100 (the issue's example cap is 500), the α search
# with 3 anchors and 1 refining solve (the default is 5 and 3), the fitted methods' settings
# below (cheaper fits, declined above 20 000 vertices).
conventions: principled   # the α search and fits minimise ∫|S−Ŝ|² da (metric projection)
solver: null
measures: [area, frobenius]
projections: [metric, area-optimal, unit-columns]
methods:
  graph-laplacian: {}
  lbo: {}
  scale-invariant: {}
  interpolated: {alpha: auto}
  equi-affine: {alpha: auto}
  curvedness: {alpha: auto}
  robust-lbo: {}
  lbo-full-mass: {}
  # fitted to each shape at its largest level (docs/beyond.md), smaller than the paper config's
  # (parts 12, m 20, 6 solves) to keep 35 meshes within the cost goal: fragments' per-part α on
  # a 3-point grid without the joint sweep; tuned-conformal from the given α = 0.4 (the paper
  # config starts from the interpolated α*, a whole α search), α tuned with β; and the three
  # decline the 11 meshes above 20 000 vertices (skipped rows with the reason)
  fragments: {params: {parts: 8, width: 0.4, alpha_grid: 3, alpha_sweeps: 0,
                       max_vertices: 20000}}
  tuned-conformal: {alpha: 0.4, params: {start: given, m: 10, max_solves: 2,
                                         max_vertices: 20000}}
  hamiltonian: {params: {m: 6, max_solves: 2, max_vertices: 20000}}
  ofp: {}
  # shared weights trained on a seeded half of this collection (docs/benchmark_methods.md):
  # its scores on the training meshes are in-sample; the held-out table is the fair one
  learned-conformal: {}
alpha_search: {xtol: 0.02, anchors: 3, refines: 1}
collections:
  real35:
    meshes: [spot-low, fish-low, torus, goathead, wingnut, bunny, penguin, koala-low,
             skull-low, scorpion-low, stuffedtoy, cat-low, plane, springer, fish, cow-low,
             spot, penguin-hr, boat, boot, sword, falconstatue, bunny-hr, hammer,
             nefertiti-low, koala, skull, scorpion, demosthenes-low, lionstatue, mountain,
             pizza, fandisk, homer, rocker-arm]
    k: {fraction: 0.10, min: 20, max: 100}
benchmark:
  collection: real35
  levels: [0.01, 0.03, 0.10]        # fractions of n, clipped to the collection's [min, max]
                                    # (at max 100: 3 distinct k for n ≤ 3 333, 1 above 10 000)
  categories: package               # shaperep/data/categories.csv (cad, scan, cartoon, genus>0, open)
  main: {measure: area, level: 0.10}
  bootstrap: {n: 1000, seed: 0}
  gallery: {methods: [graph-laplacian, lbo, interpolated, equi-affine, robust-lbo, tuned-conformal]}
  interactive:
    meshes: [spot-low, fandisk, torus]
    methods: [graph-laplacian, lbo, interpolated, tuned-conformal]
  view: {elev: 15, azim: -60, vertical_axis: y}   # most of the collection is y-up

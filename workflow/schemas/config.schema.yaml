$schema: "https://json-schema.org/draft/2020-12/schema"
description: shaperep workflow configuration (config/config.yaml, config/demo.yaml)
type: object
definitions:
  registry_name:
    description: >-
      a method of the registry (methods/*.py, SHAPEREP_METHOD_PATH, entry points; see
      `shaperep methods`); checked against the registry when the workflow is planned
    type: string
    pattern: "^[a-z][a-z0-9-]*$"
  method_name:
    description: a key of `methods` (or of `sensitivity.methods`)
    type: string
    pattern: "^[a-z][a-z0-9-]*$"
  method_entry:
    type: object
    properties:
      method:
        $ref: "#/definitions/registry_name"
        description: "the registry method this entry runs (default: the key)"
      params: {type: object, description: "method parameters (see `shaperep methods`)"}
      alpha: {$ref: "#/definitions/alpha"}
    additionalProperties: false
  variant_entry:
    description: a sweep variant must say which registry method it runs
    allOf:
      - {$ref: "#/definitions/method_entry"}
      - {required: [method]}
  methods:
    type: object
    minProperties: 1
    propertyNames: {$ref: "#/definitions/method_name"}
    additionalProperties: {$ref: "#/definitions/method_entry"}
  mesh_entry:
    type: object
    properties:
      source: {type: string, description: "registry name, file or procedural:NAME[:LEVEL]"}
      k: {type: integer, minimum: 1, description: "k_max: the basis size (the paper's k)"}
      close_holes: {type: boolean, default: false}
      components:
        type: string
        enum: [refuse, largest]
        default: refuse
        description: "several connected components: refuse or keep the largest"
      mse_vs_k:
        type: array
        items: {type: integer, minimum: 1}
        minItems: 1
        description: this mesh's k values for mse_vs_k.csv (default the global mse_vs_k)
      alpha:
        type: object
        description: per-method α overrides for this mesh
        propertyNames: {$ref: "#/definitions/method_name"}
        additionalProperties: {$ref: "#/definitions/alpha"}
      view: {$ref: "#/definitions/view"}
    required: [source, k]
    additionalProperties: false
  alpha:
    description: a fixed α in [0, 1], "auto" for the α search, or null (method default)
    oneOf:
      - {type: number, minimum: 0, maximum: 1}
      - {type: string, enum: [auto]}
      - {type: "null"}
  view:
    type: object
    properties:
      elev: {type: number}
      azim: {type: number}
      vertical_axis: {type: string, enum: [x, y, z]}
    additionalProperties: false
properties:
  conventions:
    type: string
    enum: [principled, paper]
    description: shaperep.conventions bundle (measure, projection, graph-Laplacian variant)
  solver:
    type: [string, "null"]
    enum: [ldlt, arpack, dense, null]
    description: eigen solver (null = the default, ldlt; arpack the baseline; dense LAPACK)
  k_policy:
    type: string
    enum: [keep, extend, shrink]
    default: keep
    description: >-
      when k cuts an eigenvalue cluster (the first-k subspace is not unique and the score
      depends on round-off): keep k and mark the rows (cluster_cut), extend k to the
      cluster's end, or shrink it to the cluster's start
  measures:
    type: array
    items: {type: string, enum: [area, frobenius, sum-squared, relative-area]}
    default: []
    description: measures reported besides the convention's own
  projections:
    type: array
    items: {type: string, enum: [metric, area-optimal, unit-columns]}
    default: []
    description: projections reported besides the convention's own
  meshes:
    type: object
    propertyNames: {pattern: "^[A-Za-z0-9-]+$"}
    additionalProperties: {$ref: "#/definitions/mesh_entry"}
  methods:
    $ref: "#/definitions/methods"
    description: >-
      {key: {method, params, alpha}}; `method` (default: the key) is the registry method, so
      one registry method may appear under several keys with different params
  alpha_search:
    type: object
    description: >-
      the α search (shaperep.spectral.alpha) minimises each method's own measure and
      projection; xtol is its tolerance in α, anchors and refines its exact solves
    default: {}
    properties:
      xtol:
        type: number
        exclusiveMinimum: 0
        maximum: 0.5
        default: 0.005
        description: the α search's tolerance in α (shaperep.spectral.alpha.DEFAULT_XTOL)
      anchors:
        type: integer
        minimum: 3
        default: 5
        description: >-
          exact anchors of the subspace α search, equispaced in [0, 1]
          (shaperep.spectral.alpha.ANCHORS; 3 is {0, ½, 1})
      refines:
        type: integer
        minimum: 1
        default: 5
        description: >-
          at most this many refining exact solves after the anchors: the approximate
          minimiser, its neighbours at xtol/2 and the steps downhill from there
          (shaperep.spectral.alpha.MAX_REFINE)
    additionalProperties: false
  mse_vs_k:
    type: array
    items: {type: integer, minimum: 1}
    minItems: 1
  gallop:
    type: [object, "null"]
    properties:
      reference: {type: string}
      k: {type: integer, minimum: 1}
      close_holes: {type: boolean}
      methods: {type: array, items: {$ref: "#/definitions/method_name"}, minItems: 1}
      poses: {type: array, items: {type: string}, minItems: 1}
      show: {type: array, items: {type: string}, minItems: 1}
    required: [reference, k, methods, poses, show]
    additionalProperties: false
  paper:
    type: array
    items:
      type: object
      properties:
        mesh: {type: string}
        method: {$ref: "#/definitions/method_name"}
        k: {type: integer, minimum: 1}
        mse: {type: number, exclusiveMinimum: 0}
        alpha: {type: number, minimum: 0, maximum: 1}
      required: [mesh, method, k, mse]
      additionalProperties: false
  figures:
    type: object
    # the paper's figN, or beyond-…: names that cannot collide with the other figure files
    propertyNames: {pattern: "^(fig[0-9]+|beyond(-[a-z0-9]+)*)$"}
    additionalProperties:
      type: object
      properties:
        mesh: {type: string}
        title: {type: string}
        panels:
          type: array
          minItems: 1
          items:
            type: string
            pattern: "^(curve:[a-z0-9-]+([+][a-z0-9-]+)*|[a-z0-9-]+)$"
            description: a method (its reconstruction) or curve:A[+B...] (α curves, one axes)
      required: [mesh, title, panels]
      additionalProperties: false
  beside_paper:
    type: object
    description: >-
      {method: paper method}: paper_comparison.csv adds this method's rows beside every
      paper row of the paper method (compares_to = the paper method)
    propertyNames: {$ref: "#/definitions/method_name"}
    additionalProperties: {$ref: "#/definitions/method_name"}
  sensitivity:
    type: [object, "null"]
    description: the sweep of the target rule `sensitivity` (one choice at a time)
    properties:
      meshes:
        type: object
        propertyNames: {pattern: "^[A-Za-z0-9-]+$"}
        additionalProperties: {$ref: "#/definitions/mesh_entry"}
      methods:
        type: object
        propertyNames: {$ref: "#/definitions/method_name"}
        additionalProperties: {$ref: "#/definitions/variant_entry"}
      quantities:
        type: array
        minItems: 1
        items:
          type: object
          properties:
            mesh: {type: string}
            method: {$ref: "#/definitions/method_name"}
            alpha: {type: number, minimum: 0, maximum: 1}
            name: {type: string}
          required: [mesh, method]
          additionalProperties: false
      choices:
        type: object
        minProperties: 1
        additionalProperties:
          type: object
          properties:
            meshes: {type: array, items: {type: string}}
            methods: {type: array, items: {$ref: "#/definitions/method_name"}}
            settings:
              type: object
              minProperties: 2
              description: setting name → override; the first is the paper's setting
              additionalProperties:
                type: object
                properties:
                  mesh: {type: string}
                  method: {$ref: "#/definitions/method_name"}
                  projection: {type: string, enum: [metric, area-optimal, unit-columns]}
                  normalisation: {type: string, enum: [none, area, bbox]}
                additionalProperties: false
          required: [settings]
          additionalProperties: false
    required: [quantities, choices]
    additionalProperties: false
  collections:
    type: object
    description: >-
      mesh collections for the leaderboard: each a list of specs or a folder of files, a rule
      for k, a policy for holes and components, an optional deterministic sample
    propertyNames: {pattern: "^[a-z][a-z0-9]*(-[a-z0-9]+)*$"}
    additionalProperties:
      type: object
      properties:
        meshes:
          type: array
          items: {type: string}
          minItems: 1
          description: registry names, files or procedural specs
        folder: {type: string, description: "a folder of mesh files (relative to the workdir)"}
        glob: {type: string, description: "which files of the folder (default *)"}
        k:
          description: a fixed k, or {fraction, min, max} of each mesh's vertex count
          oneOf:
            - {type: integer, minimum: 1}
            - type: object
              properties:
                fraction: {type: number, exclusiveMinimum: 0, maximum: 1}
                min: {type: integer, minimum: 1}
                max: {type: integer, minimum: 1}
              required: [fraction, max]
              additionalProperties: false
        close_holes: {type: boolean, default: false}
        components: {type: string, enum: [refuse, largest], default: refuse}
        sample: {type: integer, minimum: 1, description: "run a deterministic sample of this many"}
        seed: {type: integer}
        methods:
          type: array
          items: {$ref: "#/definitions/method_name"}
          description: method keys to run (default every configured method)
      required: [k]
      oneOf:
        - {required: [meshes]}
        - {required: [folder]}
      additionalProperties: false
  rate_distortion:
    type: [object, "null"]
    description: spectral compression view (bits per coefficient, band size)
    properties:
      bits:
        type: array
        items: {type: integer, minimum: 1, maximum: 24}
        minItems: 1
        default: [4, 6, 8, 10, 12]
        description: bits per quantised coefficient, one rate–distortion point each
      band:
        type: integer
        minimum: 1
        default: 16
        description: coefficients per quantisation band (shaperep.spectral.compression)
      draco_bits:
        type: array
        description: Draco quantisation levels (bits per coordinate); needs DracoPy (codec extra)
        items: {type: integer, minimum: 1, maximum: 30}
    additionalProperties: false
  invariance:
    type: [object, "null"]
    description: invariance view (k pairs; per mesh a pose with the same connectivity)
    properties:
      k: {type: integer, minimum: 2, default: 50, description: "eigenpairs compared"}
      poses:
        type: object
        additionalProperties: {type: string}
    additionalProperties: false
  benchmark:
    type: [object, "null"]
    description: >-
      the benchmark (docs/benchmark.md): one collection run as one cached job per (mesh,
      method) at several k levels (one basis at the largest, prefixes for the rest), a mesh a
      method declines or fails on kept as a row with its reason; leaderboards per category
      and overall with bootstrap intervals, rank and cost figures, a gallery, interactive
      viewers and one static page under results/benchmark/
    properties:
      collection: {type: string, description: "a key of collections (its k must be a rule)"}
      levels:
        type: array
        items: {type: number, exclusiveMinimum: 0, maximum: 1}
        minItems: 1
        description: >-
          k levels as fractions of n, clipped to the collection's k.min and k.max; the largest
          must equal collections.NAME.k.fraction (default [that fraction])
      categories:
        description: >-
          "package" (default): shaperep/data/categories.csv; or {category: [source names]}
        oneOf:
          - {type: string, enum: [package]}
          - type: object
            additionalProperties: {type: array, items: {type: string}}
        default: package
      main:
        type: object
        description: the (measure, level) of the figures (default the conventions' measure, the largest level)
        properties:
          measure: {type: string, enum: [area, frobenius, sum-squared, relative-area]}
          level: {type: number, exclusiveMinimum: 0, maximum: 1}
        additionalProperties: false
      bootstrap:
        type: object
        description: resamples of the meshes for the 95 % intervals, and their seed
        properties:
          n: {type: integer, minimum: 10, default: 1000}
          seed: {type: integer, default: 0}
        additionalProperties: false
      gallery:
        type: object
        description: per-vertex error maps, one figure per mesh
        properties:
          methods:
            type: array
            items: {$ref: "#/definitions/method_name"}
            description: "the panels (default: every method of the collection)"
        additionalProperties: false
      interactive:
        type: object
        description: interactive viewers (their jobs keep the reconstructions)
        properties:
          meshes: {type: array, items: {type: string}, description: "source names", default: []}
          methods:
            type: array
            items: {$ref: "#/definitions/method_name"}
            description: "the menu's reconstructions (default: every method)"
        additionalProperties: false
      view: {$ref: "#/definitions/view"}
      views:
        type: object
        description: per-mesh gallery views (source name → view), over `view`
        additionalProperties: {$ref: "#/definitions/view"}
    required: [collection]
    additionalProperties: false
required: [conventions, methods]
# A config names meshes (with their mse_vs_k plan), or collections, or both; without
# collections, meshes and mse_vs_k are required (if/then gives the one-line message).
if: {not: {required: [collections]}}
then: {required: [meshes, mse_vs_k]}
additionalProperties: false

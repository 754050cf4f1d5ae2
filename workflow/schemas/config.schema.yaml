$schema: "https://json-schema.org/draft/2020-12/schema"
description: shaperep workflow configuration (config/config.yaml, config/demo.yaml)
type: object
definitions:
  method_name:
    type: string
    enum: [graph-laplacian, lbo, scale-invariant, interpolated, equi-affine]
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
  eps:
    type: number
    exclusiveMinimum: 0
    maximum: 10
    description: ε, curvature regularisation as a fraction of the median |K|
  solver:
    type: [string, "null"]
  measures:
    type: array
    items: {type: string, enum: [area, frobenius, sum-squared, relative-area]}
    description: measures reported besides the convention's own
  projections:
    type: array
    items: {type: string, enum: [metric, area-optimal, unit-columns]}
    description: projections reported besides the convention's own
  meshes:
    type: object
    minProperties: 1
    propertyNames: {pattern: "^[A-Za-z0-9-]+$"}
    additionalProperties:
      type: object
      properties:
        source: {type: string, description: "registry name, file or procedural:NAME[:LEVEL]"}
        k: {type: integer, minimum: 1, description: "k_max: the basis size (the paper's k)"}
        close_holes: {type: boolean, default: false}
        alpha:
          type: object
          description: per-method α overrides for this mesh
          propertyNames: {$ref: "#/definitions/method_name"}
          additionalProperties: {$ref: "#/definitions/alpha"}
        view: {$ref: "#/definitions/view"}
      required: [source, k]
      additionalProperties: false
  methods:
    type: object
    minProperties: 1
    propertyNames: {$ref: "#/definitions/method_name"}
    additionalProperties:
      type: object
      properties:
        params: {type: object, description: "method parameters (see `shaperep methods`)"}
        alpha: {$ref: "#/definitions/alpha"}
      additionalProperties: false
  alpha_search:
    type: object
    properties:
      grid: {type: integer, minimum: 3}
      xtol: {type: number, exclusiveMinimum: 0}
      measure: {type: [string, "null"]}
      projection: {type: [string, "null"]}
    required: [grid, xtol]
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
    propertyNames: {pattern: "^fig[0-9]+$"}
    additionalProperties:
      type: object
      properties:
        mesh: {type: string}
        title: {type: string}
        panels:
          type: array
          minItems: 1
          items: {type: string, pattern: "^(curve:)?[a-z-]+$"}
      required: [mesh, title, panels]
      additionalProperties: false
required: [conventions, eps, meshes, methods, alpha_search, mse_vs_k]
additionalProperties: false

$schema: "https://json-schema.org/draft/2020-12/schema"
title: fricjam stability study (config/stability.yaml)
description: >
  Parameter points of figs/stability.pdf. The points are built by the standard pack and
  validate rules, with the protocol, packings_per_seed and analysis options of the
  workflow config; only the points, their seeds and the sliding test are set here.
type: object
additionalProperties: false
required: [points, friction]
properties:
  seeds:
    description: seeds per point, 0 .. seeds-1 (one pack job each)
    type: integer
    minimum: 1
    default: 1
  points:
    description: >
      parameter points, each entry expanded into the cross product of its lists like a
      `studies` entry of the workflow config
    type: array
    minItems: 1
    items:
      type: object
      additionalProperties: false
      required: [model, N, mu]
      properties:
        model:
          description: ga or cs (frictionless disks have no friction axis)
          type: string
          enum: [ga, cs]
        N:
          type: array
          minItems: 1
          items: {type: integer, multipleOf: 2, minimum: 2}
        Na:
          description: asperities on a small disk (ga only, >= 3)
          type: array
          minItems: 1
          items: {type: integer, minimum: 3}
        mu:
          description: mu_eff (ga) or Coulomb coefficient (cs), > 0
          type: array
          minItems: 1
          items: {type: number, exclusiveMinimum: 0}
      allOf:
        - if: {properties: {model: {const: ga}}}
          then: {required: [Na]}
        - if: {properties: {model: {const: cs}}}
          then:
            properties:
              Na: {description: "cs has no asperities: omit Na", not: {}}
  friction:
    description: two-disk sliding test, largest |f_t/f_n| per GA pair type
    type: object
    additionalProperties: false
    required: [Na, mu]
    properties:
      Na:
        type: array
        minItems: 1
        items: {type: integer, minimum: 3}
      mu:
        type: array
        minItems: 1
        items: {type: number, exclusiveMinimum: 0}
      overlap:
        description: deepest asperity overlap of the sliding pair, in units of sigma_ij
        type: number
        exclusiveMinimum: 0
        default: 1.0e-6

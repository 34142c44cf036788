$schema: "https://json-schema.org/draft/2020-12/schema"
title: fricjam finite-size study (config/finite_size.yaml)
description: >
  Parameter points of figs/finite_size.pdf and results/finite_size/fits.csv. The points are
  built by the standard pack, validate and contacts rules, with the protocol,
  packings_per_seed and analysis options of the workflow config; only the points, the
  packings each needs and the bootstrap are set here.
type: object
additionalProperties: false
required: [points]
properties:
  bootstrap:
    description: bootstrap replicates of the fits' standard errors
    type: integer
    minimum: 2
    default: 1000
  seed:
    description: seed of the bootstrap
    type: integer
    minimum: 0
    default: 0
  points:
    description: >
      parameter points, each entry expanded into the cross product of its lists like a
      `studies` entry of the workflow config, with the packings each point needs (made as
      ceil(packings / n) seed files of the point's n = packings_per_seed)
    type: array
    minItems: 1
    items:
      type: object
      additionalProperties: false
      required: [model, N, packings]
      properties:
        model:
          type: string
          enum: [ga, cs, frictionless]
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
        packings:
          description: packings per point, at least
          type: integer
          minimum: 2
      allOf:
        - if: {properties: {model: {const: ga}}}
          then: {required: [Na, mu]}
        - if: {properties: {model: {const: cs}}}
          then:
            required: [mu]
            properties:
              Na: {description: "cs has no asperities: omit Na", not: {}}
        - if: {properties: {model: {const: frictionless}}}
          then:
            properties:
              Na: {description: "frictionless disks have no asperities: omit Na", not: {}}
              mu: {description: "frictionless disks have no friction: omit mu", not: {}}

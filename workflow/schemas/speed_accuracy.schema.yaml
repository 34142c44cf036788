$schema: "https://json-schema.org/draft/2020-12/schema"
title: fricjam speed-accuracy study (config/speed_accuracy.yaml)
description: >
  Ensembles of protocol settings and simpler models, each compared with the default
  setting's ensemble at its point (workflow/rules/speed_accuracy.smk,
  fricjam.stages.speed_accuracy). Every object forbids unknown keys.
type: object
additionalProperties: false
required: [points, settings]
properties:
  seed:
    description: study seed; each arm's root seed derives from it and the arm's key
    type: integer
    minimum: 0
    default: 0
  scale:
    description: multiplies every packing count (at least 2 per arm); 1 is the shipped study
    type: number
    exclusiveMinimum: 0
    default: 1
  packings:
    description: packings per arm where a point does not say
    type: integer
    minimum: 2
    default: 64
  default:
    description: the setting of fricjam's defaults, the reference of every comparison
    type: string
    default: default
  alpha:
    description: family-wise false-alarm rate of the table (Holm correction over its rows)
    type: number
    exclusiveMinimum: 0
    exclusiveMaximum: 1
    default: 0.05
  resolution:
    description: per observable, the difference the study calls negligible
    type: object
    additionalProperties: false
    default: {}
    properties:
      phi: {type: number, exclusiveMinimum: 0, default: 0.005}
      z_pp: {type: number, exclusiveMinimum: 0, default: 0.05}
      rattler_fraction: {type: number, exclusiveMinimum: 0, default: 0.02}
      p_xi_top: {type: number, exclusiveMinimum: 0, default: 0.02}
      nu: {type: number, exclusiveMinimum: 0, default: 0.01}
      lost_fraction: {type: number, exclusiveMinimum: 0, default: 0.05}
  points:
    description: parameter points; mu is a list, the other keys single values
    type: array
    minItems: 1
    items:
      type: object
      additionalProperties: false
      required: [model, N]
      properties:
        model: {type: string, enum: [ga, cs, frictionless]}
        N: {type: integer, multipleOf: 2, minimum: 2}
        Na: {type: integer, minimum: 3}
        packings: {type: integer, minimum: 2, description: packings per arm at this point}
        mu:
          type: array
          minItems: 1
          items: {type: number, exclusiveMinimum: 0}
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
              mu: {description: "frictionless disks have mu = 0: omit mu", not: {}}
  settings:
    description: setting name (used in paths) -> its options
    type: object
    minProperties: 1
    propertyNames: {pattern: "^[A-Za-z0-9][A-Za-z0-9_.+-]*$"}
    additionalProperties:
      type: object
      additionalProperties: false
      properties:
        kind:
          description: >
            protocol (a cheaper or other method), strict (the strictest stopping rule) or
            control (a null control: the same physics by another route)
          type: string
          enum: [protocol, strict, control]
          default: protocol
        models:
          description: models the setting applies to
          type: array
          minItems: 1
          items: {type: string, enum: [ga, cs, frictionless]}
          default: [ga, cs, frictionless]
        max_packings:
          description: model -> at most this many packings per arm (a dear setting)
          type: object
          additionalProperties: false
          default: {}
          properties:
            ga: {type: integer, minimum: 2}
            cs: {type: integer, minimum: 2}
            frictionless: {type: integer, minimum: 2}
        protocol:
          description: QuenchParameters overrides, as the protocol section of the main config
          $ref: "config.schema.yaml#/properties/protocol"
          default: {}
  fidelity:
    description: >
      name -> a simpler model's default arm compared with the default arm of `against`
      at the same mu
    type: object
    default: {}
    propertyNames: {pattern: "^[A-Za-z0-9][A-Za-z0-9_.+-]*$"}
    additionalProperties:
      type: object
      additionalProperties: false
      required: [model, against, N, mu, packings]
      properties:
        model: {type: string, enum: [ga, cs, frictionless]}
        Na: {type: integer, minimum: 3}
        N: {type: integer, multipleOf: 2, minimum: 2}
        mu:
          type: array
          minItems: 1
          items: {type: number, exclusiveMinimum: 0}
        packings: {type: integer, minimum: 2}
        against:
          type: object
          additionalProperties: false
          required: [model]
          properties:
            model: {type: string, enum: [ga, cs]}
            Na: {type: integer, minimum: 3}
      allOf:
        - if: {properties: {model: {const: ga}}}
          then: {required: [Na]}

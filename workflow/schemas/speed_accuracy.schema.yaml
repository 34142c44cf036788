$schema: "https://json-schema.org/draft/2020-12/schema"
title: fricjam speed-accuracy study (config/speed_accuracy.yaml)
description: >
  Protocol settings compared against a reference setting from the same seeds
  (workflow/rules/speed_accuracy.smk). Every object forbids unknown keys.
type: object
additionalProperties: false
required: [points, settings]
properties:
  seed:
    description: root seed of every pack job
    type: integer
    minimum: 0
    default: 0
  packings:
    description: packings per point and setting (fricjam pack --count)
    type: integer
    minimum: 1
    default: 4
  reference:
    description: the setting every other one is compared with (the strictest)
    type: string
    default: reference
  default:
    description: the setting of fricjam's defaults, marked in the figure
    type: string
    default: default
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
        models:
          description: models the setting applies to
          type: array
          minItems: 1
          items: {type: string, enum: [ga, cs, frictionless]}
          default: [ga, cs, frictionless]
        packings:
          description: >
            packings per point for this setting, at most the reference's (absent: the
            top-level packings, a default from another key: speed_accuracy.smk)
          type: integer
          minimum: 1
        protocol:
          description: QuenchParameters overrides, as the protocol section of the main config
          $ref: "config.schema.yaml#/properties/protocol"
          default: {}

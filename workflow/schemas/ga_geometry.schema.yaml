$schema: "https://json-schema.org/draft/2020-12/schema"
title: fricjam GA-geometry study (config/ga_geometry.yaml)
description: >
  Readings of the GA geometry, each a named set of protocol overrides, at GA points, with
  CS reference arms, judged against the paper's statements
  (workflow/rules/ga_geometry.smk, fricjam.stages.ga_geometry). Every object forbids
  unknown keys; a reading's protocol is the main config's protocol section, by $ref.
type: object
additionalProperties: false
required: [points, readings]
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
    description: packings per arm where a point does not say, and of the cs_reference_mu arms
    type: integer
    minimum: 2
    default: 64
  points:
    description: >
      parameter points, the cross product of the lists; every reading at each GA point,
      one reference arm at each point of the other models
    type: array
    minItems: 1
    items:
      type: object
      additionalProperties: false
      required: [model, N]
      properties:
        model: {type: string, enum: [ga, cs, frictionless]}
        N:
          type: array
          minItems: 1
          items: {type: integer, multipleOf: 2, minimum: 2}
        Na:
          type: array
          minItems: 1
          items: {type: integer, minimum: 3}
        mu:
          type: array
          minItems: 1
          items: {type: number, exclusiveMinimum: 0}
        packings: {type: integer, minimum: 2, description: packings per arm at this point}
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
  protocol:
    description: >
      QuenchParameters overrides of every arm (GA and reference), under each reading's
      own; over the main config's protocol
    $ref: "config.schema.yaml#/properties/protocol"
    default: {}
  cs_reference_mu:
    description: >
      extra CS friction coefficients, one arm each at the N of every cs point: CS at the
      friction a GA arm measures (statements S4m, S5m take the closest within 5%)
    type: array
    default: []
    items: {type: number, exclusiveMinimum: 0}
  readings:
    description: >
      reading name (used in paths; 'reference' is the arms without asperities) -> its
      protocol overrides, applied over the main config's protocol at every GA point
    type: object
    minProperties: 1
    propertyNames:
      description: "'reference' names the arms without asperities: give the reading another name"
      pattern: "^[A-Za-z0-9][A-Za-z0-9_.+-]*$"
      not: {const: reference}
    additionalProperties:
      type: object
      additionalProperties: false
      properties:
        protocol:
          description: QuenchParameters overrides, as the protocol section of the main config
          $ref: "config.schema.yaml#/properties/protocol"
          default: {}

$schema: "https://json-schema.org/draft/2020-12/schema"
title: fricjam workflow configuration
description: >
  Configuration of the fricjam Snakemake workflow (see config/README.md). Every object
  forbids unknown keys, so a misspelt key is an error, not a silently ignored setting.
type: object
additionalProperties: false
required: [studies]
properties:
  packings_per_seed:
    description: packings made by one pack job (one seed); their streams are SeedSequence(seed).spawn(count)
    type: integer
    minimum: 1
    default: 8
  seeds:
    description: number of seeds per parameter point; seeds 0 .. seeds-1
    type: integer
    minimum: 1
    default: 1
  protocol:
    description: >
      overrides of fricjam.protocol.QuenchParameters fields, passed to `fricjam pack` as
      --dphi, --max-overlap, ... (underscores become dashes); omitted fields keep the
      fricjam defaults
    type: object
    additionalProperties: false
    default: {}
    properties:
      dphi: {type: number, exclusiveMinimum: 0}
      vtol: {type: number, exclusiveMinimum: 0}
      window: {type: number, exclusiveMinimum: 1}
      max_overlap: {type: number, exclusiveMinimum: 0}
      start: {type: string, enum: [contact, zero]}
      search: {type: string, enum: [bisection, secant]}
      minimizer: {type: string, enum: ["", fire, damped]}
      ftol: {type: number, exclusiveMinimum: 0}
      max_steps: {type: integer, minimum: 1}
      capped_relaxations: {type: integer, minimum: 0}
      max_minimizations: {type: integer, minimum: 1}
      max_force_evaluations: {type: integer, minimum: 1}
      dt_max: {type: number, exclusiveMinimum: 0}
      dt_start: {type: number, exclusiveMinimum: 0}
      damping: {type: number, exclusiveMinimum: 0}
      dt_damped: {type: number, exclusiveMinimum: 0}
      skin: {type: number, exclusiveMinimum: 0}
      kt_ratio: {type: number, exclusiveMinimum: 0}
      large_asperities: {type: string, enum: [similar, same_count]}
      ga_core: {type: string, enum: [rim, inner, none]}
      large_asperity_size: {type: string, enum: [common_rho, own_rho, common_radius]}
      asperity_skin: {type: number, minimum: 0}
      near_skin: {type: number, minimum: 0}
      projective: {type: number, minimum: 0}
      drift_budget: {type: number, exclusiveMinimum: 0}
      approach: {type: integer, minimum: 0}
      expand: {type: number, minimum: 1}
      fire_max_resets: {type: integer, minimum: 0}
      rotation_residual: {type: string, enum: [coordinate, asperity]}
      saddle_escapes: {type: integer, minimum: 0}
  analysis:
    description: options of the validate, contacts and aggregate stages
    type: object
    additionalProperties: false
    default: {}
    properties:
      rattler_rule:
        description: rattler rule that defines the non-rattlers (fricjam validate --rattler-rule)
        type: string
        enum: [constraints, paper]
        default: constraints
      eigen_tolerance:
        description: an eigenvalue is positive when > eigen_tolerance * max eigenvalue
        type: number
        exclusiveMinimum: 0
        default: 1.0e-12
      free_rotations:
        description: a GA disk whose rotation no contact holds, exempt from the stability count (its zero mode expected) or making its packing unstable (fricjam validate --free-rotations)
        type: string
        enum: [exempt, unstable]
        default: exempt
      xi_split:
        description: mobilization separating low from high (fricjam contacts --xi-split)
        type: number
        exclusiveMinimum: 0
        default: 0.5
      xi_bins:
        description: bins of the cumulative mobilization distribution A(xi) in (0, 1]
        type: integer
        minimum: 1
        default: 50
  figures:
    description: which parameter points the figures single out
    type: object
    additionalProperties: false
    default: {}
    properties:
      main_N:
        description: system size of the main panels (Fig. 3, CS in Fig. 4)
        type: integer
        multipleOf: 2
        minimum: 2
        default: 48
  modes:
    description: frequency bins of D(omega) and of the mode and overlap curves (Fig. 5)
    type: object
    additionalProperties: false
    default: {}
    properties:
      omega_min:
        description: lowest edge of the logarithmic frequency bins (fricjam aggregate --omega-min)
        type: number
        exclusiveMinimum: 0
        default: 1.0e-4
      omega_max:
        description: highest edge of the frequency bins (fricjam aggregate --omega-max)
        type: number
        exclusiveMinimum: 0
        default: 100.0
      omega_bins:
        description: logarithmic frequency bins (fricjam aggregate --omega-bins)
        type: integer
        minimum: 2
        default: 60
  response:
    description: >
      response to compression and shear (Fig. 5 inset): which GA points at figures.main_N
      get it, and the fricjam response options
    type: object
    additionalProperties: false
    default: {}
    properties:
      mu:
        description: GA mu_eff values (of the studies, at figures.main_N) with a response stage
        type: array
        items: {type: number, exclusiveMinimum: 0}
        default: [0.001, 1]
      Na:
        description: GA asperity numbers (of the studies, at figures.main_N) with a response stage
        type: array
        items: {type: integer, minimum: 3}
        default: [16]
      dphi0:
        description: compression of the reference state (fricjam response --dphi0)
        type: number
        exclusiveMinimum: 0
        default: 1.0e-6
      total:
        description: total compression in phi and total shear strain (fricjam response --total)
        type: number
        exclusiveMinimum: 0
        default: 1.0e-8
      steps:
        description: relaxed increments of each perturbation (fricjam response --steps)
        type: integer
        minimum: 1
        default: 10
      ftol:
        description: relaxation tolerance of the response (fricjam response --ftol)
        type: number
        exclusiveMinimum: 0
        default: 1.0e-8
  fig1:
    description: >
      Fig. 1: twin CS and GA packings (same initial condition, same contact network), the
      sliding curves of both force laws and the GA geometry (workflow/rules/fig1.smk)
    type: object
    additionalProperties: false
    default: {}
    properties:
      N:
        description: number of disks of the twin packings
        type: integer
        multipleOf: 2
        minimum: 2
        default: 6
      Na:
        description: asperities on a small GA disk
        type: integer
        minimum: 3
        default: 16
      mu:
        description: GA mu_eff and CS Coulomb mu of the packings and the sliding curves
        type: number
        exclusiveMinimum: 0
        default: 0.3
      seed:
        description: first root seed tried (fricjam twins --seed)
        type: integer
        minimum: 0
        default: 0
      max_seeds:
        description: root seeds tried at most, seed .. seed + max_seeds - 1 (fricjam twins --max-seeds)
        type: integer
        minimum: 1
        default: 100
      max_rattlers:
        description: a twin has at most this many rattlers in each model; null for no limit
        type: [integer, "null"]
        minimum: 0
        default: 0
      pair:
        description: pair type of the sliding curves (fricjam slide --pair)
        type: string
        enum: [small-small, small-large, large-large]
        default: small-small
      overlap:
        description: fixed overlap of the sliding curves relative to sigma_ij (fricjam slide --overlap)
        type: number
        exclusiveMinimum: 0
        default: 1.0e-3
      n_points:
        description: points on each sliding curve (fricjam slide --n-points)
        type: integer
        minimum: 2
        default: 400
  finite_size:
    description: >
      overrides of top-level keys of the finite-size study file (config/finite_size.yaml),
      checked with that file against its own schema
    type: object
  speed_accuracy:
    description: >
      overrides of top-level keys of the speed-accuracy study file
      (config/speed_accuracy.yaml), e.g. --config 'speed_accuracy={scale: 0.25}'; checked
      with that file against its own schema
    type: object
  stability:
    description: >
      overrides of top-level keys of the stability study file (config/stability.yaml),
      checked with that file against its own schema
    type: object
  studies:
    description: >
      parameter points; each entry is expanded into the cross product of its lists
      (model x N x Na x mu x seed)
    type: array
    minItems: 1
    items:
      type: object
      additionalProperties: false
      required: [model, N]
      properties:
        model:
          type: string
          enum: [ga, cs, frictionless]
        N:
          description: numbers of disks (even, >= 2)
          type: array
          minItems: 1
          items: {type: integer, multipleOf: 2, minimum: 2}
        Na:
          description: asperities on a small disk (ga only, >= 3)
          type: array
          minItems: 1
          items: {type: integer, minimum: 3}
        mu:
          description: mu_eff (ga) or Coulomb coefficient (cs), > 0; not for frictionless
          type: array
          minItems: 1
          items: {type: number, exclusiveMinimum: 0}
        packings_per_seed:
          description: >
            packings per pack job for this entry's points, in place of the top-level
            packings_per_seed (a point listed by two entries must get one value)
          type: integer
          minimum: 1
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

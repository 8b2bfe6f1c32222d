# Fig. 5's own keys (config/experiments/fig5.yaml); the common ones are in common.yaml.
fig5:
  controller:
    type: string
    description: Controller config (a stem in config/ or a path).
  physics_rate:
    type: double
    default_value: 1000.0
    description: Physics steps per simulated second [Hz].
    validation:
      gt<>: [0.0]
  force:
    type: double
    description: Force on each crest body [N]; the two flanks share the crest's total.
  ramp:
    type: double
    default_value: 0.2
    description: Rise and fall of each push [s].
    validation:
      gt_eq<>: [0.0]
  friction:
    type: double
    description: Isotropic Coulomb coefficient of the floor.
    validation:
      gt_eq<>: [0.0]
  phases:
    type: yaml
    description: >-
      The push phases, each {start, end, windows: [pushed window indices], bends: [{crest:
      [bodies], flanks: [bodies]}]}.
  checks:
    min_drop:
      type: double
      default_value: 0.10
      description: Each pushed window's amplitude falls at least this fraction in its phase.
    max_other:
      type: double
      default_value: 0.10
      description: The window not pushed moves less than this fraction.
    recovery_s:
      type: double
      default_value: 0.9
      description: From this long after a release to the next phase (or the end) [s] ...
    tolerance:
      type: double
      default_value: 0.05
      description: ... every amplitude is within this fraction of nominal.

# Fig. 2's own keys (config/experiments/fig2.yaml); the common ones are in common.yaml.
fig2:
  controller:
    type: string
    description: Controller config (a stem in config/ or a path).
  physics_rate:
    type: double
    default_value: 1000.0
    description: Physics steps per simulated second [Hz].
    validation:
      gt<>: [0.0]
  push_start:
    type: double
    description: The crest pushes start [s].
    validation:
      gt_eq<>: [0.0]
  push_end:
    type: double
    description: The crest pushes end [s].
    validation:
      gt<>: [0.0]
  force:
    type: double
    description: Force on each pushed module [N].
  friction:
    type: double
    description: Isotropic Coulomb coefficient of the floor.
    validation:
      gt_eq<>: [0.0]
  checks:
    min_drop:
      type: double
      default_value: 0.05
      description: A_d must fall at least this fraction during the push.
    recovery_s:
      type: double
      default_value: 2.5
      description: and be back within 5 % of A_0 this long after the release [s].

# Fig. 2's own keys (config/experiments/fig2.yaml); the common ones are in common.yaml.
fig2:
  controller:
    type: string
    description: Controller config (a stem in config/ or a path).
  scenario:
    type: string
    description: The world and its pushes (a scenario in config/scenarios or a path).
  pose_rate:
    type: double
    default_value: 50.0
    description: Body poses per simulated second [Hz].
    validation:
      gt<>: [0.0]
  variants:
    type: yaml
    description: >-
      The runs, each {label[, overrides: controller keys][, open_loop: true]}.
  checks:
    min_drop:
      type: double
      default_value: 0.05
      description: A_d must fall at least this fraction during the push.
    recovery_s:
      type: double
      default_value: 2.5
      description: and be back within 5 % of A_0 this long after the release [s].

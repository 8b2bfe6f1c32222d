# Fig. 7's own keys (config/experiments/fig7.yaml); the common ones are in common.yaml.
fig7:
  controller:
    type: string
    description: Controller config (a stem in config/ or a path).
  scenario:
    type: string
    description: The world (a scenario in config/scenarios or a path).
  pose_rate:
    type: double
    default_value: 20.0
    description: Body poses per simulated second [Hz].
    validation:
      gt<>: [0.0]
  variants:
    type: yaml
    description: >-
      The runs, each {label[, overrides: controller keys][, open_loop: true]}; the first is
      compared with the last (rigid).

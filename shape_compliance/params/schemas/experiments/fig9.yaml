# Fig. 9's own keys (config/experiments/fig9.yaml); the common ones are in common.yaml.
fig9:
  controller:
    type: string
    description: Controller config (a stem in config/ or a path).
  scenario:
    type: string
    description: The world (a scenario in config/scenarios or a path).
  pose_rate:
    type: double
    default_value: 100.0
    description: Body poses per simulated second [Hz].
    validation:
      gt<>: [0.0]
  settle_after:
    type: double
    default_value: 4.0
    description: The roll is compared from here to the end [s].
    validation:
      gt_eq<>: [0.0]
  calibrate_gravity:
    type: bool
    default_value: false
    description: F_g from an open-loop stance on flat ground before the rise.
  calibration_skip:
    type: double
    default_value: 1.0
    description: The calibration stance is averaged after this settling time [s].
    validation:
      gt_eq<>: [0.0]
  variants:
    type: yaml
    description: >-
      The runs, each {label[, overrides: controller keys][, open_loop: true]}; the first is
      checked against the last (rigid).
  checks:
    max_roll_ratio:
      type: double
      default_value: 0.5
      description: The compliant body's |roll| at most this fraction of the rigid body's.

# Fig. 6's own keys (config/experiments/fig6.yaml); the common ones are in common.yaml.
fig6:
  controller:
    type: string
    description: Controller config (a stem in config/ or a path).
  scenario:
    type: string
    description: The world (a scenario in config/scenarios or a path).
  pose_rate:
    type: double
    default_value: 50.0
    description: Body poses per simulated second [Hz].
    validation:
      gt<>: [0.0]
  final_window:
    type: double
    default_value: 0.5
    description: The final pose is the mean over the last this many seconds [s].
    validation:
      gt<>: [0.0]
  contact_tolerance:
    type: double
    default_value: 0.005
    description: A module touches what is under it within this clearance [m].
    validation:
      gt_eq<>: [0.0]
  variants:
    type: yaml
    description: >-
      The runs, each {label[, overrides: controller keys][, open_loop: true]}; the first is
      checked against the last (rigid).
  checks:
    min_lowering:
      type: double
      default_value: 0.01
      description: The compliant body's cantilevered modules end at least this much lower [m].

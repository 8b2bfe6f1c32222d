# Fig. 5's own keys (config/experiments/fig5.yaml); the common ones are in common.yaml.
fig5:
  controller:
    type: string
    description: Controller config (a stem in config/ or a path).
  scenario:
    type: string
    description: The world and its bends (a scenario in config/scenarios or a path).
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
  pushed_windows:
    type: yaml
    description: >-
      The windows (0-based) each phase of the scenario's bends pushes, one list per phase in
      time order; a phase is the bends sharing a start and an end.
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

# Fig. 10's own keys (config/experiments/fig10.yaml); the common ones are in common.yaml.
fig10:
  controllers:
    type: yaml
    description: >-
      The controllers, left to right as in the paper's chart, each {label, config[, name]
      [, set: controller keys]}.
  only:
    type: yaml
    default_value: null
    description: >-
      A name, config or label (or a list of them) to run alone; null for every controller. A
      rigid twin goes with its controller.
  rigid_twins:
    type: bool
    default_value: true
    description: Each force-driven controller also runs with compliance off.
  compliance_rule:
    type: string
    default_value: literal
    description: >-
      matched: M, B, K scaled so that every controller flattens as much as
      compliance_reference under a uniform torque against the bend; literal: the files' M, B, K.
    validation:
      one_of<>: [[literal, matched]]
  compliance_reference:
    type: string
    default_value: fig10_nine_windows
    description: The controller config whose compliance the matched rule copies.
  amplitude_floor:
    type: yaml
    default_value: null
    description: >-
      A number bounds the window amplitudes from below (0: no bend flips); null: no bound.
  compliance_scale:
    type: double
    default_value: 1.0
    description: M, B, K of every force-driven controller divided by this.
    validation:
      gt<>: [0.0]
  physics_rate:
    type: double
    default_value: 1000.0
    description: Physics steps per simulated second [Hz].
    validation:
      gt<>: [0.0]
  solver_iterations:
    type: int
    default_value: 20
    description: The physics engine's constraint solver iterations per step.
    validation:
      gt_eq<>: [1]
  friction:
    type: double
    description: Isotropic snake-floor Coulomb coefficient.
    validation:
      gt_eq<>: [0.0]
  peg_friction:
    type: double
    default_value: 1.0
    description: Multiplies the snake's coefficient at the pegs.
    validation:
      gt_eq<>: [0.0]
  board:
    type: yaml
    default_value: null
    description: >-
      {seed: N}: one peg board for every trial (the paper's protocol), clear of every start
      the jitter gives; null: a board per trial, from the trial's seed.
  pegs:
    density:
      type: double
      description: Pegs per square metre (the target of the random sequential addition).
      validation:
        gt<>: [0.0]
    radius:
      type: double
      description: Peg radius [m].
      validation:
        gt<>: [0.0]
    min_gap:
      type: double
      description: Least surface-to-surface distance between pegs [m].
      validation:
        gt_eq<>: [0.0]
    keep_out_gap:
      type: double
      description: Least distance from a peg to the body at the start [m].
      validation:
        gt_eq<>: [0.0]
    region:
      back:
        type: double
        description: The peg centres' region starts this far behind the start [m].
      front:
        type: double
        description: and ends this far ahead [m].
      half_width:
        type: double
        description: Half its width [m].
        validation:
          gt<>: [0.0]
    max_tries:
      type: int
      default_value: 2000
      description: Consecutive rejections before the array is left as it is.
      validation:
        gt_eq<>: [1]
  start:
    yaw_jitter:
      type: double
      default_value: 0.0
      description: Uniform +- yaw of the start about the body's principal axis [rad].
      validation:
        gt_eq<>: [0.0]
    shift:
      type: double
      default_value: 0.0
      description: Uniform +- shift of the start in x and y [m].
      validation:
        gt_eq<>: [0.0]
  calibrate_offset:
    type: bool
    default_value: true
    description: F_offset per controller from a free run (no pegs).
  calibration:
    periods:
      type: int
      default_value: 3
      description: Whole wave periods averaged ...
      validation:
        gt_eq<>: [1]
    skip_periods:
      type: int
      default_value: 1
      description: ... after this many (the start from rest).
      validation:
        gt_eq<>: [0]
    seed:
      type: int
      default_value: 0
      description: Seed of the calibration run's start.
  claims:
    type: yaml
    default_value: []
    description: >-
      The paper's claims, each {name, links: [[better config, worse config], ...]}; lower
      cycles per metre is better; Holm-corrected over every link.
  statistics:
    level:
      type: double
      default_value: 0.05
      description: Family-wise level, Holm over every link of every claim.
      validation:
        bounds<>: [0.0, 1.0]
    interval:
      type: double
      default_value: 0.95
      description: Confidence of the bootstrap (median, geometric mean) and Wilson intervals.
      validation:
        bounds<>: [0.0, 1.0]
    resamples:
      type: int
      default_value: 10000
      description: Bootstrap resamples.
      validation:
        gt_eq<>: [1]
    seed:
      type: int
      default_value: 0
      description: The bootstrap's generator seed (the same trials give the same intervals).

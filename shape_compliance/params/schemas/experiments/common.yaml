# The keys every experiment file takes (config/experiments/*.yaml, and `experiment --set`), in
# generate_parameter_library's form (shape_compliance.params.schema). Each experiment's own
# keys are in the file of its name beside this one; a key in neither is an error.
experiment:
  trials:
    type: int
    default_value: 1
    description: Trials per variant (trial i uses seed + i); `--trials` replaces it.
    validation:
      gt_eq<>: [1]
  duration:
    type: double
    description: Simulated seconds per run.
    validation:
      gt<>: [0.0]
  control_rate:
    type: double
    default_value: 200.0
    description: The controller's rate [Hz]; a whole fraction of the physics rate.
    validation:
      gt<>: [0.0]
  engine:
    type: string
    default_value: ''
    description: Physics engine of the bridge; empty for the bridge's default (pybullet).
    validation:
      one_of<>: [['', pybullet, mujoco]]
  sea:
    type: yaml
    default_value: {}
    description: >-
      SEA module parameters set on the bridge (`sea: {stiffness: 7.0}`), checked by the
      bridge's schema; empty for the plant as described.

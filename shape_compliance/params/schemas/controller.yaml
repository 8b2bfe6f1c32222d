# The controller node's parameters (shape_controller, controller_lifecycle), in
# generate_parameter_library's form. shape_compliance.control.factory takes its defaults and
# single-field checks from here; docs/parameters.md's tables are generated from it
# (tools/parameter_tables.py).
shape_controller:
  joint_names:
    type: string_array
    default_value: [joint_01, joint_02, joint_03, joint_04, joint_05, joint_06, joint_07, joint_08, joint_09, joint_10, joint_11, joint_12, joint_13, joint_14, joint_15, joint_16, joint_17, joint_18]
    description: Joints commanded, in the order of the command arrays
    read_only: true
    validation:
      size_gt<>: [1]
      unique<>: null
  shape_family:
    type: string
    default_value: serpenoid
    description: >-
      Shape function: serpenoid, windows, torsional_windows, hexapod_legs, learned, cpg or
      cpg_force
    read_only: true
    validation:
      one_of<>: [[serpenoid, windows, torsional_windows, hexapod_legs, learned, cpg, cpg_force]]
  shape_joints:
    type: string
    default_value: odd
    description: 'Driven joints: ''odd'' (in-plane joints of a snake), ''even'' or ''all'''
    read_only: true
    validation:
      one_of<>: [[odd, even, all]]
  active_joints:
    type: int_array
    default_value: []
    description: Explicit 0-based indices of the driven joints (overrides shape_joints)
    read_only: true
    validation:
      unique<>: null
      lower_element_bounds<>: [0]
  dynamics:
    type: string
    default_value: dmp
    description: '''dmp'' (eq. 10, gains per shape parameter) or ''admittance'' (eq. 9, gains per joint)'
    read_only: true
    validation:
      one_of<>: [[dmp, admittance]]
  mass:
    type: double_array
    default_value: [1.0]
    description: M per shape parameter (dmp) or per joint (admittance) [N m s^2]
    validation:
      not_empty<>: null
  damping:
    type: double_array
    default_value: [10.0]
    description: B per shape parameter or per joint [N m s]
    validation:
      lower_element_bounds<>: [0.0]
  stiffness:
    type: double_array
    default_value: [20.0]
    description: K per shape parameter or per joint [N m]
    validation:
      lower_element_bounds<>: [0.0]
  compliant_parameters:
    type: string_array
    default_value: []
    description: 'Names of the compliant shape parameters (empty: all)'
    read_only: true
  compliance_enabled:
    type: bool
    default_value: true
    description: 'False: F_sigma = 0, the nominal shape is held (a rigid baseline); J^T tau_ext is still measured and reported'
    read_only: true
  adaptation_time_constant:
    type: double
    default_value: 0.0
    description: 'Slow adaptation of sigma_0 from the persistent shape force: time constant [s], 0 = off, else >= 10'
    read_only: true
    validation:
      bounds<>: [0.0, 3600.0]
  adaptation_max_deviation:
    type: double
    default_value: 0.2
    description: Bound on the adapted change of sigma_0 [parameter units]
    read_only: true
    validation:
      bounds<>: [0.0, 1.57]
  compliance_sign:
    type: double
    default_value: 1.0
    description: +1 compliant, -1 anti-compliant (F = F_g - J^T tau)
    read_only: true
    validation:
      one_of<>: [[1.0, -1.0]]
  friction_offset:
    type: double_array
    default_value: []
    description: F_offset per shape parameter, subtracted from the shape force [N m]
  gravity_feedforward:
    type: double_array
    default_value: []
    description: F_g per shape parameter, added to the shape force [N m]
  effort_sign:
    type: double
    default_value: -1.0
    description: tau_ext = effort_sign * measured effort
    read_only: true
    validation:
      one_of<>: [[1.0, -1.0]]
  offset:
    type: double
    default_value: 0.0
    description: Nominal offset kappa [rad]
    read_only: true
    validation:
      bounds<>: [-1.0, 1.0]
  amplitude:
    type: double
    default_value: 0.8
    description: Nominal amplitude A [rad]
    read_only: true
    validation:
      bounds<>: [0.0, 1.57]
  spatial_frequency:
    type: double
    default_value: 1.5
    description: Nominal spatial frequency eta [rad per unit s, s in 0..2 pi]
    read_only: true
    validation:
      bounds<>: [0.0, 6.0]
  temporal_frequency:
    type: double
    default_value: 0.0
    description: Nominal temporal frequency omega [rad/s]
    read_only: true
    validation:
      bounds<>: [-10.0, 10.0]
  window_amplitudes:
    type: double_array
    default_value: []
    description: 'Nominal amplitude per activation window [rad] (empty: amplitude)'
    read_only: true
  ramp_offset_rate:
    type: double
    default_value: 0.5
    description: Largest rate of change of kappa toward a goal [rad/s]
    validation:
      bounds<>: [0.001, 10.0]
  ramp_amplitude_rate:
    type: double
    default_value: 0.5
    description: Largest rate of change of amplitudes toward a goal [rad/s]
    validation:
      bounds<>: [0.001, 10.0]
  ramp_spatial_frequency_rate:
    type: double
    default_value: 0.5
    description: Largest rate of change of eta toward a goal [1/s]
    validation:
      bounds<>: [0.001, 10.0]
  ramp_temporal_frequency_rate:
    type: double
    default_value: 1.0
    description: Largest rate of change of omega toward a goal [rad/s^2]
    validation:
      bounds<>: [0.001, 20.0]
  joint_position_limit:
    type: double
    default_value: 1.57
    description: Commanded |theta| limit [rad]
    validation:
      bounds<>: [0.01, 3.14]
  joint_velocity_limit:
    type: double
    default_value: 10.0
    description: Commanded |d theta / dt| limit [rad/s]
    validation:
      bounds<>: [0.01, 10000.0]
  sigma_lower:
    type: double_array
    default_value: []
    description: 'Lower bound per shape parameter (empty: none)'
  sigma_upper:
    type: double_array
    default_value: []
    description: 'Upper bound per shape parameter (empty: none)'
  window_count:
    type: int
    default_value: 3
    description: Number of activation windows for the 'peaks*' layouts
    read_only: true
    validation:
      bounds<>: [1, 64]
  window_layout:
    type: string
    default_value: peaks
    description: 'Window centres: ''peaks'' (highest curvature), ''peaks_and_zeros'', ''joints'' (one per driven joint)'
    read_only: true
    validation:
      one_of<>: [[peaks, peaks_and_zeros, joints]]
  window_centers:
    type: double_array
    default_value: []
    description: Explicit window centres mu_j at phase 0 (overrides the layout)
    read_only: true
  window_spacing:
    type: double
    default_value: 0.0
    description: 'Recirculation spacing in s (0: that of the centres)'
    read_only: true
    validation:
      bounds<>: [0.0, 6.3]
  window_width:
    type: double
    default_value: 0.5235987755982988
    description: Window width psi in units of s
    read_only: true
    validation:
      bounds<>: [0.001, 10000.0]
  window_travel:
    type: bool
    default_value: false
    description: Windows move with the wave and recirculate (eq. 15)
    read_only: true
  window_ghosts:
    type: bool
    default_value: true
    description: Ghost windows beyond the body ends (continuity at recirculation)
    read_only: true
  window_normalize:
    type: bool
    default_value: true
    description: Divide a travelling lattice by its sum at a centre
    read_only: true
  window_normalize_static:
    type: bool
    default_value: false
    description: 'Static planar windows: divide each joint''s window weights by their sum (equal amplitudes give A at every joint)'
    read_only: true
  window_twists:
    type: double_array
    default_value: []
    description: 'Nominal twist phi_k of each torsional window [rad] (empty: zeros)'
    read_only: true
  leg_joint_arc_length:
    type: double_array
    default_value: [0.3333333333333333, 0.6666666666666666]
    description: Arc length of the two distal joints along a leg, base 0 to toe 1
    read_only: true
  leg_sigmoid_steepness:
    type: double
    default_value: 10.0
    description: lambda of the sigmoid leg curve, eq. (19)
    read_only: true
    validation:
      bounds<>: [0.01, 1000.0]
  leg_sigmoid_midpoint:
    type: double
    default_value: 0.5
    description: mu of the sigmoid leg curve, eq. (19)
    read_only: true
    validation:
      bounds<>: [0.0, 1.0]
  learned_basis_file:
    type: string
    default_value: ''
    description: .npz with components, mean[, nominal_scores] of a learned basis
    read_only: true
  cpg_amplitude_rate:
    type: double
    default_value: 20.0
    description: a of the CPG amplitude dynamics r_dd = a (a/4 (R - r) - r_d)
    read_only: true
    validation:
      bounds<>: [0.01, 1000.0]
  cpg_coupling:
    type: double
    default_value: 4.0
    description: Nearest-neighbour phase coupling of the CPG [rad/s]
    read_only: true
    validation:
      gt<>: [0.0]
      lt_eq<>: [1000.0]
  rate:
    type: double
    default_value: 200.0
    description: Control rate [Hz]; dt is measured on the node clock (sim time with use_sim_time)
    validation:
      bounds<>: [1.0, 2000.0]
  trigger:
    type: string
    default_value: timer
    description: >-
      What starts a tick: 'timer', an rclpy timer at `rate` in the executor; 'deadline', a
      control thread of its own on absolute deadlines at `rate` (steady clock, so not with
      use_sim_time); 'feedback', each joint state, stamped like it (lockstep with a
      simulator, or a robot whose modules report at their own rate); 'joint_states' is the
      former name of 'feedback'
    read_only: true
    validation:
      one_of<>: [[timer, deadline, feedback, joint_states]]
  deadline_spin_us:
    type: int
    default_value: 0
    description: >-
      trigger 'deadline': stop sleeping this long before each deadline and poll the clock,
      trading a busy core for less wake-up latency [us]
    read_only: true
    validation:
      bounds<>: [0, 2000]
  shape_state_decimation:
    type: int
    default_value: 1
    description: >-
      Publish ~/shape_state every this many ticks (1: every tick, what a bag of the run needs;
      0: never)
    validation:
      bounds<>: [0, 100000]
  commands_array_decimation:
    type: int
    default_value: 1
    description: >-
      Publish ~/commands (the Float64MultiArray for ros2_control) every this many ticks (1:
      every tick, what a forward_command_controller needs; 0: never); ~/joint_commands is
      always published every tick
    validation:
      bounds<>: [0, 100000]
  feedback_timeout_periods:
    type: int
    default_value: 5
    description: 'Watchdog: joint states older than this many periods stop force integration'
    validation:
      bounds<>: [1, 10000]
  watchdog_action:
    type: string
    default_value: nominal
    description: 'On stale feedback: ''nominal'' relaxes the shape to nominal while the gait runs on; ''hold'' freezes the command and the gait'
    validation:
      one_of<>: [[nominal, hold]]
  tuning_ramp_time:
    type: double
    default_value: 1.0
    description: Time over which live changes of gains, forcing and limits take effect [s]
    validation:
      bounds<>: [0.0, 60.0]
  diagnostics_period:
    type: double
    default_value: 1.0
    description: Period of /diagnostics [s, wall]
    validation:
      bounds<>: [0.05, 60.0]
  max_amplitude:
    type: double
    default_value: 1.2
    description: Largest amplitude a goal may ask for [rad]
    validation:
      bounds<>: [0.0, 3.14]
  max_offset:
    type: double
    default_value: 0.8
    description: Largest |offset| a goal may ask for [rad]
    validation:
      bounds<>: [0.0, 3.14]
  max_spatial_frequency:
    type: double
    default_value: 4.0
    description: Largest spatial frequency a goal may ask for
    validation:
      bounds<>: [0.0, 10.0]
  max_temporal_frequency:
    type: double
    default_value: 3.0
    description: Largest |temporal frequency| a goal may ask for [rad/s]
    validation:
      bounds<>: [0.0, 20.0]
  input_queue_depth:
    type: int
    default_value: 100
    description: 'Depth of the /joint_states subscription: a burst is validated (and counted) message by message; the newest valid one is used'
    read_only: true
    validation:
      bounds<>: [1, 10000]
  joint_states_qos:
    type: string
    default_value: sensor_data
    description: 'QoS of the joint_states subscription (REP 2003): sensor_data, best effort, so any driver matches it and a late sample is dropped, not waited for; reliable, for a lockstep simulator that sends one joint state per command. Depth: input_queue_depth'
    read_only: true
    validation:
      one_of<>: [[sensor_data, reliable]]
  command_history_depth:
    type: int
    default_value: 1
    description: 'History of the reliable ~/joint_commands and ~/commands publishers: a reader that falls behind gets at most this many old commands (a driver wants only the newest; a recorder that must keep every command wants more)'
    read_only: true
    validation:
      bounds<>: [1, 1000]
  allow_extra_joints:
    type: bool
    default_value: false
    description: Accept joint states that also carry joints not in joint_names
  thread_priority:
    type: int
    default_value: 0
    description: 'SCHED_FIFO priority of the control thread, 1-99 (0: the normal scheduler); needs CAP_SYS_NICE or an rtprio limit, else a warning'
    read_only: true
    validation:
      bounds<>: [0, 99]

# PyBullet bridge for the 18-module series-elastic snake: every parameter at its default.
# ros2 run shape_compliance sim_bridge --ros-args --params-file \
#     $(ros2 pkg prefix --share shape_compliance)/config/bridge/sim_snake.yaml
/**:
  ros__parameters:
    scenario: ''                # config/scenarios/<name>.yaml or a path; '' = the values below
    physics_rate: 1000.0        # Hz, physics steps per simulated second (>= 500)
    publish_rate: 200.0         # Hz, /joint_states and /clock ticks (5 physics steps each)
    pose_rate: 50.0             # Hz, /sim/body_poses (0 = off)
    mode: realtime              # realtime | lockstep
    lockstep_timeout: 1.0       # s wall, then advance with the last command (a miss)
    command_topic: joint_commands  # relative; the launch files remap it to the controller's
    duration: 0.0               # s simulated, then exit 0; 0 = run forever (or the scenario's)
    stop_when_out_of_pegs: false  # end when the front half has left the pegs' hull (Fig. 10)
    wait_for_subscribers: 0     # publish nothing until /joint_states has this many subscribers
    wait_for_topics: ''         # with it, also wait for a subscriber on each of these topics
    gui: false
    description:
      publish: true             # robot_description; false beside robot_state_publisher
      ros2_control: false
      joint_commands_topic: /robot_joint_commands
      joint_states_topic: /robot_joint_states
    tf:
      world_frame: world
      frame_prefix: ''          # before every robot frame, e.g. robot1/
      link_transforms: auto
    seed: -1                    # every random draw; -1 = the scenario's seed, else 0
    gravity: 9.81               # m/s^2
    initial_joint_positions: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
                              0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]  # rad, head first
    base_pose: [0.0, 0.0, 0.0]  # head module [x m, y m, yaw rad], lying on the ground
    # YAML strings. Push links are body indices: 0 = head module .. 17 = module 18,
    # 18 = tail cap. mode flatten: toward the head-tail line in the ground plane;
    # mode world: along direction. Optional: ramp [s], line (head_tail | principal),
    # balance (true: the balanced pushes together exert no net force or yaw moment). Example:
    # "[{links: [3, 4, 5], start: 1.0, end: 3.5, force: 4.0, mode: flatten, ramp: 0.2}]"
    pushes: '[]'
    pegs: '[]'                  # "[{x: -0.3, y: 0.1, radius: 0.02}, [-0.6, -0.1, 0.02]]"
    peg_friction: 1.0
    solver_iterations: 50
    engine: pybullet            # pybullet | mujoco (docs/simulator.md, Two engines)
    sea:                        # series-elastic modules (sources: docs/simulator.md)
      control_strategy: ''      # '' = the robot's: strategy3 (snake) | strategy4 | motor_servo
      firmware_rate: 1000.0     # Hz, the firmware sub-steps each physics step
      stiffness: 10.0           # N m/rad, rubber spring (lab logs: median 10.1)
      stiffnesses: []           # N m/rad per module, head first; [] = stiffness for all
      stiffness_spread: false   # true: seeded per-module draw with the logged spread
      damping: 0.05             # N m s/rad, on the deflection rate (estimate)
      hysteresis_torque: 0.0    # N m, half-height of the rubber's loop; 0 = off
      hysteresis_deflection: 0.02  # rad, over which the hysteresis builds up
      torque_limit: 6.722369098712447  # N m, stall torque at full PWM (from the motor and gear)
      no_load_speed: 3.2406113332158317  # rad/s, 30.9 rpm (from the motor and gear)
      gear_efficiency: 0.75     # of the 349:1 gear train
      motor_inertia: 0.004      # kg m^2 at the output (estimate, 1e-3 to 1.2e-2)
      strategy3_kp: 5.0         # PWM/rad (SEA snake)
      strategy3_ki: 2.0         # PWM/(rad s), 0.002 per 1 kHz sample
      strategy3_kd: 1.5         # PWM s/rad (HEBI: 0; the model's stabiliser)
      strategy3_i_clamp: 0.5    # PWM
      strategy4_kp: 10.0        # N m/rad (Snake Monster)
      strategy4_kd: 0.03        # N m s/rad, 30 per 1 kHz sample
      strategy4_max_effort: 12.0  # N m
      velocity_kp: 0.1          # PWM/(rad/s)
      velocity_ki: 0.1          # PWM/rad, 0.0001 per 1 kHz sample
      velocity_i_clamp: 0.2     # PWM
      velocity_ff: 0.30858375077261935  # PWM/(rad/s), ffVel
      velocity_dead_zone: 0.01  # rad/s
      velocity_lowpass: 0.0014426950408889636  # s, output low-pass gain 0.5 per sample
      torque_kp: 0.75           # PWM/(N m), HEBI SEA-snake default
      torque_kd: 0.001          # PWM s/(N m), 1 per 1 kHz sample, on the measurement
      torque_ff: 0.1487570803262696  # PWM/(N m), ffTor
      torque_dead_zone: 0.01    # N m
      torque_lowpass: 0.006153129380622035  # s, output low-pass gain 0.15 per 1 kHz sample
      torque_d_on_error: false  # HEBI: D on the measured effort (the hexapod: true)
      motor_gain: 60.0          # 1/s, motor_servo only
      motor_max_velocity: 3.0   # rad/s, motor_servo only
      joint_limit: 1.5707963267948966  # rad, commands clipped
      effort_noise_std: 0.001   # N m, sensor noise (logs: scatter <= 0.004 between samples)
      effort_bias: 0.0          # N m
      effort_spike_probability: 0.0  # fault: per joint and tick
      effort_spike_magnitude: 0.0    # N m, random sign
    snake:
      friction_mode: isotropic  # isotropic (braided sleeve) | anisotropic (open ground)
      friction: 0.2             # isotropic Coulomb coefficient
      friction_axial: 0.1       # anisotropic, along the body (nominal)
      friction_lateral: 0.6     # anisotropic, sideways (nominal)
      self_collision: false
    fault:                      # fault injection, all off
      drop_probability: 0.0     # joint state not published
      delay_ticks: 0            # joint states this many ticks late
      stall_joint: ''           # e.g. joint_05: its motor stops following commands ...
      stall_start: 0.0          # s ... from here
      stall_end: 0.0            # s ... to here (<= stall_start: for ever)
      restart_at: 0.0           # s: reset the simulation once (sim time back to 0); 0 = never

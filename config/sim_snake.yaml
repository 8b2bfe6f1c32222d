# PyBullet bridge for the 18-module series-elastic snake: every parameter at its default.
# ros2 run shape_compliance sim_bridge --ros-args --params-file config/sim_snake.yaml
/sim_bridge:
  ros__parameters:
    scenario: ''                # config/scenarios/<name>.yaml or a path; '' = the values below
    physics_rate: 1000.0        # Hz, physics steps per simulated second (>= 500)
    publish_rate: 200.0         # Hz, /joint_states and /clock ticks (5 physics steps each)
    pose_rate: 50.0             # Hz, /sim/body_poses (0 = off)
    mode: realtime              # realtime | lockstep
    lockstep_timeout: 1.0       # s wall, then advance with the last command (a miss)
    command_topic: /shape_controller/joint_commands
    duration: 0.0               # s simulated, then exit 0; 0 = run forever (or the scenario's)
    stop_when_out_of_pegs: false  # end when the front half has left the pegs' hull (Fig. 10)
    wait_for_subscribers: 0     # publish nothing until /joint_states has this many subscribers
    wait_for_topics: ''         # with it, also wait for a subscriber on each of these topics
    gui: false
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
    sea:                        # series-elastic module (estimates, see sim_bridge/sea.py)
      stiffness: 8.0            # N m/rad, natural-rubber torsional spring
      damping: 0.05             # N m s/rad, on the deflection rate
      torque_limit: 7.0         # N m, the motor stalls there
      motor_gain: 60.0          # 1/s, motor position loop
      motor_max_velocity: 3.0   # rad/s
      joint_limit: 1.5707963267948966  # rad, commands clipped
      effort_noise_std: 0.0     # N m, fault: Gaussian noise on the reported effort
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

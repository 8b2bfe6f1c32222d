# The sim_bridge node's parameters, in generate_parameter_library's YAML form: type,
# default_value, description, read_only and validation (bounds<>: [low, high] inclusive,
# one_of<>: [[choices]]). Nested mappings are the dotted groups (sea.stiffness, ...). The
# node declares its parameters from this file and checks them before it builds anything; the
# sea.* and snake.* defaults are those of sim_bridge.plant.sea.SEAParams and
# sim_bridge.plant.snake.SnakeParams (a test keeps them equal). Everything is read at start only.
sim_bridge:
  scenario:
    type: string
    default_value: ''
    description: 'Scenario YAML (a path, or a name in config/scenarios); empty: the simulation is described
      by the parameters below'
    read_only: true
  physics_rate:
    type: double
    default_value: 1000.0
    description: 'Physics steps per simulated second [Hz] (explicit SEA spring: >= 500)'
    read_only: true
    validation:
      bounds<>: [500.0, 20000.0]
  publish_rate:
    type: double
    default_value: 200.0
    description: Joint-state ticks per simulated second [Hz]; physics_rate / publish_rate steps per
      tick
    read_only: true
    validation:
      bounds<>: [1.0, 2000.0]
  pose_rate:
    type: double
    default_value: 50.0
    description: /sim/body_poses and /tf rate [Hz, sim time]; 0 = off
    read_only: true
    validation:
      bounds<>: [0.0, 2000.0]
  mode:
    type: string
    default_value: realtime
    description: '''realtime'' (wall-clock paced) or ''lockstep'' (wait for the command stamped like
      the last joint state)'
    read_only: true
    validation:
      one_of<>: [[realtime, lockstep]]
  lockstep_timeout:
    type: double
    default_value: 1.0
    description: 'Lockstep: wall seconds to wait for a command before advancing with the last one'
    read_only: true
    validation:
      bounds<>: [0.001, 3600.0]
  command_topic:
    type: string
    default_value: joint_commands
    description: sensor_msgs/JointState commands (positions by joint name) [rad]; relative
      names resolve in the bridge's namespace (the launch files remap joint_commands to the
      controller's ~/joint_commands beside it)
    read_only: true
  duration:
    type: double
    default_value: 0.0
    description: Simulated seconds to run, then exit with code 0; 0 = forever (or the scenario's duration)
    read_only: true
    validation:
      bounds<>: [0.0, 1000000000.0]
  stop_when_out_of_pegs:
    type: bool
    default_value: false
    description: End the run (exit 0) once the front half of the snake has left the pegs' convex hull
      (Fig. 10)
    read_only: true
  wait_for_subscribers:
    type: int
    default_value: 0
    description: 'Publish nothing until /joint_states has this many subscribers (e.g. 2: controller
      and recorder), so that a recorded run starts at its first tick; in lockstep also until the
      command topic has a publisher (the way back for the first answer)'
    read_only: true
    validation:
      bounds<>: [0, 100]
  wait_for_topics:
    type: string
    default_value: ''
    description: 'With wait_for_subscribers: also wait until each of these topics (space-separated,
      e.g. "/sim/body_poses /clock") has a subscriber, for a recorder that finds the bridge''s other
      topics after it starts'
    read_only: true
  gui:
    type: bool
    default_value: false
    description: Open the PyBullet GUI
    read_only: true
  description:
    publish:
      type: bool
      default_value: true
      description: Publish robot_description (latched); false where robot_state_publisher publishes
        it (Jazzy's controller manager takes the first description it receives)
      read_only: true
    ros2_control:
      type: bool
      default_value: false
      description: Add a <ros2_control> block (plugin
        joint_state_topic_hardware_interface/JointStateTopicSystem, 1.1.0 or later; position
        commands; position, velocity and effort states) to robot_description
      read_only: true
    joint_commands_topic:
      type: string
      default_value: /robot_joint_commands
      description: 'ros2_control block: where the hardware plugin publishes its position commands
        (sensor_msgs/JointState)'
      read_only: true
    joint_states_topic:
      type: string
      default_value: /robot_joint_states
      description: 'ros2_control block: where the hardware plugin reads the joint states'
      read_only: true
  tf:
    world_frame:
      type: string
      default_value: world
      description: Fixed frame of /tf's world -> base_link (the simulator's ground truth) and of
        /sim/body_poses
      read_only: true
    frame_prefix:
      type: string
      default_value: ''
      description: 'Prefix of every robot frame on /tf and /tf_static (robot_state_publisher''s
        frame_prefix, e.g. "robot1/"); the world frame has none'
      read_only: true
    link_transforms:
      type: string
      default_value: auto
      description: 'Link transforms from the joint states on /tf and /tf_static: ''bridge'' (this
        node), ''none'' (robot_state_publisher does it), ''auto'' (bridge where robot_state_publisher
        is not installed)'
      read_only: true
      validation:
        one_of<>: [[auto, bridge, none]]
  seed:
    type: int
    default_value: -1
    description: 'Seed of every random draw (sensor noise, faults, random terrain); -1: the scenario''s
      seed, or 0'
    read_only: true
    validation:
      bounds<>: [-1, 2147483647]
  gravity:
    type: double
    default_value: 9.81
    description: Gravitational acceleration [m/s^2], toward -z
    read_only: true
    validation:
      bounds<>: [0.0, 100.0]
  initial_joint_positions:
    type: double_array
    default_value: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    description: Joint angles at start, head first [rad]
    read_only: true
  base_pose:
    type: double_array
    default_value: [0.0, 0.0, 0.0]
    description: 'Head module at start: [x m, y m, yaw rad], on the ground'
    read_only: true
  pushes:
    type: string
    default_value: '[]'
    description: Scripted forces, YAML list of {links, start, end, force [N], mode
      ('flatten'|'world'|'bend'), direction, ramp [s], line ('head_tail'|'principal'), balance
      (bool), flanks (a bend's held bodies)}; links are body indices 0 (head) .. 18 (tail cap)
    read_only: true
  pegs:
    type: string
    default_value: '[]'
    description: Static cylinders, YAML list of {x, y, radius[, height]} or [x, y, radius] [m]
    read_only: true
  peg_friction:
    type: double
    default_value: 1.0
    description: Peg friction (multiplied with the snake friction)
    read_only: true
    validation:
      bounds<>: [0.0, 10.0]
  solver_iterations:
    type: int
    default_value: 50
    description: Iterations of the physics engine's constraint solver
    read_only: true
    validation:
      bounds<>: [1, 1000]
  engine:
    type: string
    default_value: pybullet
    description: 'Physics engine: ''pybullet'' (the default) or ''mujoco'' (the same robot, terrain
      and SEA modules on MuJoCo''s contacts; docs/simulator.md, Two engines)'
    read_only: true
    validation:
      one_of<>: [[pybullet, mujoco]]
  sea:
    control_strategy:
      type: string
      default_value: ''
      description: 'Module firmware: ''strategy3'' (position PID on the output into the PWM), ''strategy4''
        (position PID into a torque loop), ''motor_servo'' (motor angle servoed, the first model);
        empty: the robot''s default (snake strategy3, hexapod strategy4)'
      read_only: true
      validation:
        one_of<>: [['', strategy3, strategy4, motor_servo]]
    firmware_rate:
      type: double
      default_value: 1000.0
      description: 'Module firmware loop rate [Hz]; each physics step is sub-stepped at it (physics_rate
        must divide it, or exceed it)'
      read_only: true
      validation:
        bounds<>: [1.0, 100000.0]
    stiffness:
      type: double
      default_value: 10.0
      description: Spring stiffness k [N m/rad]
      read_only: true
      validation:
        bounds<>: [0.01, 10000.0]
    stiffnesses:
      type: double_array
      default_value: []
      description: 'Per-module stiffnesses [N m/rad], one per joint, head first; empty: stiffness (or
        its spread) for all'
      read_only: true
    stiffness_spread:
      type: bool
      default_value: false
      description: Draw each module's stiffness (seeded) with the spread of the lab's logs around stiffness
      read_only: true
    damping:
      type: double
      default_value: 0.05
      description: Damping on the spring deflection rate [N m s/rad]
      read_only: true
      validation:
        bounds<>: [0.0, 100.0]
    hysteresis_torque:
      type: double
      default_value: 0.0
      description: 'Half-height of the rubber''s hysteresis loop [N m]; 0: off'
      read_only: true
      validation:
        bounds<>: [0.0, 100.0]
    hysteresis_deflection:
      type: double
      default_value: 0.02
      description: Deflection over which the hysteresis builds up [rad]
      read_only: true
      validation:
        bounds<>: [1.0e-06, 1.0]
    torque_limit:
      type: double
      default_value: 6.722369098712447
      description: 'Stall torque at the output at full PWM [N m] (48 V, 69.9 ohm, 0.0374 N m/A, 349:1, 0.75)'
      read_only: true
      validation:
        bounds<>: [0.01, 1000.0]
    no_load_speed:
      type: double
      default_value: 3.2406113332158317
      description: 'Output speed at full PWM without load [rad/s] (48 V x 225 rpm/V / 349)'
      read_only: true
      validation:
        bounds<>: [0.01, 1000.0]
    gear_efficiency:
      type: double
      default_value: 0.75
      description: 'Gear-train efficiency: the output gets this share of the motor torque when the motor
        drives, the load must supply its inverse to drive the motor'
      read_only: true
      validation:
        bounds<>: [0.01, 1.0]
    motor_inertia:
      type: double
      default_value: 0.004
      description: 'Rotor and gear inertia at the output [kg m^2] (estimate, 1e-3 to 1.2e-2)'
      read_only: true
      validation:
        bounds<>: [1.0e-09, 10.0]
    strategy3_kp:
      type: double
      default_value: 5.0
      description: strategy3 position gain [PWM/rad]
      read_only: true
      validation:
        bounds<>: [0.0, 10000.0]
    strategy3_ki:
      type: double
      default_value: 2.0
      description: strategy3 integral gain [PWM/(rad s)]
      read_only: true
      validation:
        bounds<>: [0.0, 10000.0]
    strategy3_kd:
      type: double
      default_value: 1.5
      description: 'strategy3 position derivative gain, on the error [PWM s/rad]; HEBI''s default 0, 1.5 the
        model''s stabiliser (docs/simulator.md)'
      read_only: true
      validation:
        bounds<>: [0.0, 10000.0]
    strategy3_i_clamp:
      type: double
      default_value: 0.5
      description: strategy3 bound of the integral term [PWM]
      read_only: true
      validation:
        bounds<>: [0.0, 1.0]
    strategy4_kp:
      type: double
      default_value: 10.0
      description: strategy4 position gain, the virtual stiffness [N m/rad]
      read_only: true
      validation:
        bounds<>: [0.0, 10000.0]
    strategy4_kd:
      type: double
      default_value: 0.03
      description: strategy4 derivative gain [N m s/rad]
      read_only: true
      validation:
        bounds<>: [0.0, 10000.0]
    strategy4_max_effort:
      type: double
      default_value: 12.0
      description: strategy4 bound of the effort target [N m]
      read_only: true
      validation:
        bounds<>: [0.01, 1000.0]
    velocity_kp:
      type: double
      default_value: 0.1
      description: velocity-loop gain [PWM/(rad/s)]
      read_only: true
      validation:
        bounds<>: [0.0, 10000.0]
    velocity_ki:
      type: double
      default_value: 0.1
      description: velocity-loop integral gain [PWM/rad]
      read_only: true
      validation:
        bounds<>: [0.0, 10000.0]
    velocity_i_clamp:
      type: double
      default_value: 0.2
      description: velocity-loop bound of the integral term [PWM]
      read_only: true
      validation:
        bounds<>: [0.0, 1.0]
    velocity_ff:
      type: double
      default_value: 0.30858375077261935
      description: velocity-loop feed-forward [PWM/(rad/s)]
      read_only: true
      validation:
        bounds<>: [0.0, 10000.0]
    velocity_dead_zone:
      type: double
      default_value: 0.01
      description: velocity-loop error dead zone [rad/s]
      read_only: true
      validation:
        bounds<>: [0.0, 100.0]
    velocity_lowpass:
      type: double
      default_value: 0.0014426950408889636
      description: velocity-loop output filter time constant [s]
      read_only: true
      validation:
        bounds<>: [0.0, 10.0]
    torque_kp:
      type: double
      default_value: 0.75
      description: effort-loop gain [PWM/(N m)]
      read_only: true
      validation:
        bounds<>: [0.0, 10000.0]
    torque_kd:
      type: double
      default_value: 0.001
      description: effort-loop derivative gain, on the measured effort [PWM s/(N m)]
      read_only: true
      validation:
        bounds<>: [0.0, 10000.0]
    torque_ff:
      type: double
      default_value: 0.1487570803262696
      description: effort-loop feed-forward [PWM/(N m)]
      read_only: true
      validation:
        bounds<>: [0.0, 10000.0]
    torque_dead_zone:
      type: double
      default_value: 0.01
      description: effort-loop error dead zone [N m]
      read_only: true
      validation:
        bounds<>: [0.0, 100.0]
    torque_lowpass:
      type: double
      default_value: 0.006153129380622035
      description: effort-loop output filter time constant [s]
      read_only: true
      validation:
        bounds<>: [0.0, 10.0]
    torque_d_on_error:
      type: bool
      default_value: false
      description: 'Effort-loop derivative on the error instead of the measured effort (HEBI: false;
        the hexapod''s labelled stabiliser: true, docs/simulator.md)'
      read_only: true
    motor_gain:
      type: double
      default_value: 60.0
      description: 'motor_servo: motor position-loop gain [1/s] (gain / physics_rate < 1)'
      read_only: true
      validation:
        bounds<>: [0.1, 10000.0]
    motor_max_velocity:
      type: double
      default_value: 3.0
      description: 'motor_servo: motor speed limit [rad/s]'
      read_only: true
      validation:
        bounds<>: [0.01, 1000.0]
    joint_limit:
      type: double
      default_value: 1.5707963267948966
      description: Commands are clipped to +-joint_limit [rad]
      read_only: true
      validation:
        bounds<>: [0.01, 3.15]
    effort_noise_std:
      type: double
      default_value: 0.001
      description: 'Gaussian noise on the reported effort [N m]: 0.001 the sensor''s, larger a fault'
      read_only: true
      validation:
        bounds<>: [0.0, 100.0]
    effort_bias:
      type: double
      default_value: 0.0
      description: Offset on the reported effort [N m]
      read_only: true
      validation:
        bounds<>: [-100.0, 100.0]
    effort_spike_probability:
      type: double
      default_value: 0.0
      description: 'Fault: probability per joint and tick of a spike on the reported effort'
      read_only: true
      validation:
        bounds<>: [0.0, 1.0]
    effort_spike_magnitude:
      type: double
      default_value: 0.0
      description: 'Fault: size of an effort spike, random sign [N m]'
      read_only: true
      validation:
        bounds<>: [0.0, 1000.0]
  snake:
    friction_mode:
      type: string
      default_value: isotropic
      description: '''isotropic'' (braided sleeve) or ''anisotropic'' (low axial, high lateral)'
      read_only: true
      validation:
        one_of<>: [[isotropic, anisotropic]]
    friction:
      type: double
      default_value: 0.2
      description: Isotropic snake-ground friction coefficient
      read_only: true
      validation:
        bounds<>: [0.0, 10.0]
    friction_axial:
      type: double
      default_value: 0.1
      description: 'Anisotropic: nominal coefficient along the body axis'
      read_only: true
      validation:
        bounds<>: [0.0, 10.0]
    friction_lateral:
      type: double
      default_value: 0.6
      description: 'Anisotropic: nominal coefficient sideways'
      read_only: true
      validation:
        bounds<>: [0.0, 10.0]
    self_collision:
      type: bool
      default_value: false
      description: Collide non-adjacent modules with each other
      read_only: true
  fault:
    drop_probability:
      type: double
      default_value: 0.0
      description: Probability that a tick's joint state is not published (in lockstep the bridge then
        advances at once with the last command)
      read_only: true
      validation:
        bounds<>: [0.0, 1.0]
    delay_ticks:
      type: int
      default_value: 0
      description: Joint states reach the controller this many ticks late (stamped with their measurement
        time; /clock is not delayed)
      read_only: true
      validation:
        bounds<>: [0, 10000]
    stall_joint:
      type: string
      default_value: ''
      description: 'Name of a joint whose motor stops following commands from stall_start to stall_end;
        empty: none'
      read_only: true
    stall_start:
      type: double
      default_value: 0.0
      description: Stall begins [s, sim time]
      read_only: true
      validation:
        bounds<>: [0.0, 1000000000.0]
    stall_end:
      type: double
      default_value: 0.0
      description: 'Stall ends [s, sim time]; <= stall_start: never'
      read_only: true
      validation:
        bounds<>: [0.0, 1000000000.0]
    restart_at:
      type: double
      default_value: 0.0
      description: Reset the simulation once at this sim time [s] (time jumps back to 0, the robot
        to its start pose; duration then counts from the restart); 0 = never
      read_only: true
      validation:
        bounds<>: [0.0, 1000000000.0]

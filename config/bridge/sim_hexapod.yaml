# PyBullet bridge for the SEA hexapod (Snake Monster) standing on flat ground; the robot, its
# start pose and its terrain are the scenario's (config/scenarios/hexapod_stand.yaml).
# ros2 run shape_compliance sim_bridge --ros-args --params-file \
#     $(ros2 pkg prefix --share shape_compliance)/config/bridge/sim_hexapod.yaml
/**:
  ros__parameters:
    scenario: hexapod_stand
    physics_rate: 1000.0        # Hz (the modules' firmware loop needs >= 1 kHz)
    publish_rate: 200.0         # Hz, /joint_states and /clock
    pose_rate: 50.0             # Hz, /sim/body_poses
    mode: realtime

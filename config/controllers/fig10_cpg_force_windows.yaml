# Fig. 10 "CPG with force" as the paper describes it (Section VI): "the only practical
# difference between the forced CPG control and the nine window shape-based compliance was that
# the shape-based controller used traveling spatial windows where the CPG approach had windows
# fixed at the joint positions". So: config/controllers/fig10_nine_windows.yaml with window_travel false; a
# static lattice has no ghosts beyond the body ends, so each joint's weights are divided by
# their sum (window_normalize_static) and equal amplitudes give A0 at every joint.
# config/controllers/fig10_cpg_force.yaml is the phase-oscillator variant (a named baseline).
/**:
  ros__parameters:
    shape_family: windows
    shape_joints: odd
    dynamics: dmp
    mass: [1.0]
    damping: [6.3]
    stiffness: [10.0]
    window_layout: joints
    window_width: 0.36959913571644626  # 2 pi / 17
    window_travel: false
    window_normalize_static: true
    amplitude: 1.0           # the paper's A0 = 1; joint limits are +-1.57 rad on this snake
    spatial_frequency: 1.5
    temporal_frequency: 1.0
    joint_position_limit: 1.57
    joint_velocity_limit: 6.0
    # F_offset ("feed-forward frictional model", Section VI): measure it on open ground with
    # forcing.OffsetEstimator and set friction_offset, one value per shape parameter (unset:
    # zero; an empty list is left out because ROS parameter files cannot type it).

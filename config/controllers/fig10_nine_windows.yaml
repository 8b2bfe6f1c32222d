# Fig. 10 "Nine Windows": one travelling window per in-plane joint, centred on the joints at
# phase 0, spacing the joint spacing 4 pi / 17, psi = half a spacing.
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
    window_travel: true
    window_ghosts: true
    window_normalize: true
    amplitude: 1.0           # the paper's A0 = 1; joint limits are +-1.57 rad on this snake
    spatial_frequency: 1.5
    temporal_frequency: 1.0
    joint_position_limit: 1.57
    joint_velocity_limit: 6.0
    # F_offset ("feed-forward frictional model", Section VI): measure it on open ground with
    # forcing.OffsetEstimator and set friction_offset, one value per shape parameter (unset:
    # zero; an empty list is left out because ROS parameter files cannot type it).

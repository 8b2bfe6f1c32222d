# Fig. 2 of the paper: whole-body amplitude compliance of a static serpenoid (omega = 0).
# sigma = (kappa, A1, A2); only the amplitudes are compliant, as in Section IV-A.
/**:
  ros__parameters:
    shape_family: serpenoid
    shape_joints: odd
    dynamics: dmp
    # M, B, K per shape parameter (kappa, A1, A2): critically damped, time constant ~0.2 s.
    mass: [0.5]
    damping: [5.0]
    stiffness: [12.0]
    compliant_parameters: [A1, A2]
    offset: 0.0
    amplitude: 0.8
    spatial_frequency: 1.5
    temporal_frequency: 0.0
    joint_position_limit: 1.57
    joint_velocity_limit: 6.0
    rate: 200.0

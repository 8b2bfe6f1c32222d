# Fig. 10 "Single Amplitude (A only)", a named variant: compliant in A alone, with its own
# M, B, K; config/controllers/fig10_single_amplitude.yaml is the paper's (A1, A2) of Section IV-A. One static
# activation window wide enough (psi = 1000) to be flat over the body, so
# theta = A sin(eta s - omega t) with sigma = (A): the serpenoid's amplitude as the single
# shape parameter (the serpenoid's (A1, A2) would also let the wave's phase comply).
/**:
  ros__parameters:
    shape_family: windows
    shape_joints: odd
    dynamics: dmp
    # One amplitude collects the torque of all nine joints: K three times the windows' one
    # (2 N m on every joint moves A by ~0.4 rad), same time constant 0.32 s.
    mass: [3.0]
    damping: [19.0]
    stiffness: [30.0]
    window_centers: [3.141592653589793]
    window_width: 1000.0
    window_travel: false
    amplitude: 1.0           # the paper's A0 = 1; joint limits are +-1.57 rad on this snake
    spatial_frequency: 1.5
    temporal_frequency: 1.0
    joint_position_limit: 1.57
    joint_velocity_limit: 6.0
    # F_offset ("feed-forward frictional model", Section VI): measure it on open ground with
    # forcing.OffsetEstimator and set friction_offset, one value per shape parameter (unset:
    # zero; an empty list is left out because ROS parameter files cannot type it).

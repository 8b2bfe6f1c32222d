# Fig. 10 "CPG": one phase oscillator per in-plane joint (after Ijspeert and Crespi 2007),
# equal frequencies, nearest-neighbour coupling with the wave's phase lags, amplitudes
# estimated from the gait. No force: r_dd = a (a/4 (R - r) - r_d) with a = 6.32, the same
# amplitude dynamics as the nine-window DMP (M = 1, B = 6.3, K = 10).
/**:
  ros__parameters:
    shape_family: cpg
    shape_joints: odd
    cpg_amplitude_rate: 6.32
    cpg_coupling: 4.0
    amplitude: 1.0           # the paper's A0 = 1; joint limits are +-1.57 rad on this snake
    spatial_frequency: 1.5
    temporal_frequency: 1.0
    joint_position_limit: 1.57
    joint_velocity_limit: 6.0
    # F_offset ("feed-forward frictional model", Section VI): measure it on open ground with
    # forcing.OffsetEstimator and set friction_offset, one value per shape parameter (unset:
    # zero; an empty list is left out because ROS parameter files cannot type it).

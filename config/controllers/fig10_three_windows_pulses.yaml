# Fig. 10 "Three Windows (pulses)", a named variant: three travelling windows at the
# highest-curvature points of sin(eta s - omega t) (eq. 15), spacing pi / eta, with psi = pi / 6
# (Fig. 5's width, a quarter of the spacing). Not the nominal gait: the envelope dips to 0.27
# between peaks and the joint trajectories are pulses; config/controllers/fig10_three_windows.yaml is the
# three-window controller on the serpenoid (psi = half the spacing, as six and nine windows).
/**:
  ros__parameters:
    shape_family: windows
    shape_joints: odd
    dynamics: dmp
    mass: [1.0]
    damping: [6.3]
    stiffness: [10.0]
    window_layout: peaks
    window_count: 3
    window_width: 0.5235987755982988   # pi / 6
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

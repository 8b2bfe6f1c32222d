# Fig. 10 "Three Windows": three travelling windows at the highest-curvature points of
# sin(eta s - omega t) (eq. 15), spacing pi / eta, passing amplitudes down the body (eq. 16).
# The nominal gait's rule for every windowed controller of Fig. 10: psi = half the spacing and
# the lattice normalized, so equal amplitudes A0 reproduce the serpenoid within 3 %
# (test_controller_configs.py). Today's psi = pi / 6 is config/controllers/fig10_three_windows_pulses.yaml.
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
    window_width: 1.0471975511965976   # pi / 3 = half of pi / eta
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

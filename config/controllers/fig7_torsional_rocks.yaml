# Fig. 7 of the paper: the Fig. 6 torsional controller with the wave travelling (omega = 1)
# over a rock pile. The windows travel with the wave and pass their twists down the body
# (eqs. 15-16), with ghost windows beyond the ends so that nothing jumps at recirculation.
/**:
  ros__parameters:
    shape_family: torsional_windows
    shape_joints: all
    dynamics: dmp
    mass: [1.0]
    damping: [6.3]
    stiffness: [10.0]
    window_centers: [1.0471975511965976, 3.141592653589793, 5.235987755982989]
    window_width: 0.5235987755982988
    window_travel: true
    window_ghosts: true
    # Equal amplitudes then keep the paper's peak amplitude 1 (the lattice sums to 1.0007).
    window_normalize: true
    window_twists: [0.0, 0.0, 0.0]
    amplitude: 1.0
    spatial_frequency: 1.5
    temporal_frequency: 1.0
    joint_position_limit: 1.57
    joint_velocity_limit: 6.0

# Fig. 6 of the paper: torsional compliance in three static windows over all 18 joints
# (Section IV-C, eqs. 17-18), omega = 0. sigma = (phi1, phi2, phi3); phi = 0 is the planar
# wave in the odd joints. The shape function is nonlinear in phi, hence the DMP (eq. 10).
/**:
  ros__parameters:
    shape_family: torsional_windows
    shape_joints: all
    dynamics: dmp
    # M, B, K per twist: critically damped, time constant 0.32 s; 2 N m on the out-of-plane
    # joints of one window twists it by ~0.3 rad.
    mass: [1.0]
    damping: [6.3]
    stiffness: [10.0]
    window_centers: [1.0471975511965976, 3.141592653589793, 5.235987755982989]
    window_width: 0.5235987755982988
    window_travel: false
    window_twists: [0.0, 0.0, 0.0]
    amplitude: 1.0           # A1 = A2 = A3 = 1
    spatial_frequency: 1.5
    temporal_frequency: 0.0
    joint_position_limit: 1.57
    joint_velocity_limit: 6.0

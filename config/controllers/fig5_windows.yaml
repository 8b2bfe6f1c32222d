# Fig. 5 of the paper: independent amplitude compliance in three static spatial activation
# windows (Section IV-B, eqs. 13-14), omega = 0. sigma = (A1, A2, A3), all compliant.
/**:
  ros__parameters:
    shape_family: windows
    shape_joints: odd
    dynamics: dmp
    # M, B, K per window amplitude: critically damped, omega_n = 3.2 rad/s (time constant
    # 0.32 s); 2 N m against the bend under one window moves its amplitude by ~0.3 rad.
    mass: [1.0]
    damping: [6.3]
    stiffness: [10.0]
    # W = 3, psi = pi / 6, mu = pi/3, pi, 5 pi/3 (the highest-curvature points of sin(1.5 s)).
    window_centers: [1.0471975511965976, 3.141592653589793, 5.235987755982989]
    window_width: 0.5235987755982988
    window_travel: false
    amplitude: 1.0
    spatial_frequency: 1.5
    temporal_frequency: 0.0
    joint_position_limit: 1.57
    joint_velocity_limit: 6.0

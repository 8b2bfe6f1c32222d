# Fig. 9 of the paper: anti-compliant hexapod on a changing slope (Section V, eq. 19).
# 18 joints, leg-major: leg i = (yaw, pitch 1, pitch 2). One shape parameter per leg over its
# two distal (pitch) joints; the yaw joints hold 0. Leg basis: curvature of the sigmoid
# alpha(s) = A / (1 + exp(lambda (s - mu))) at the distal joints, per-leg s from base (0) to
# toe (1): joints at s = 1/3, 2/3, mu = 1/2, so beta = (-1, +1) (see shapes/hexapod.py).
/**:
  ros__parameters:
    shape_family: hexapod_legs
    joint_names: [leg1_yaw, leg1_pitch1, leg1_pitch2, leg2_yaw, leg2_pitch1, leg2_pitch2,
                  leg3_yaw, leg3_pitch1, leg3_pitch2, leg4_yaw, leg4_pitch1, leg4_pitch2,
                  leg5_yaw, leg5_pitch1, leg5_pitch2, leg6_yaw, leg6_pitch1, leg6_pitch2]
    active_joints: [1, 2, 4, 5, 7, 8, 10, 11, 13, 14, 16, 17]
    leg_joint_arc_length: [0.3333333333333333, 0.6666666666666666]
    leg_sigmoid_steepness: 10.0
    leg_sigmoid_midpoint: 0.5
    dynamics: dmp
    # M, B, K per leg: critically damped, time constant 0.32 s; a 2 N m change of the two
    # distal torques in opposite senses moves a leg's amplitude by ~0.4 rad.
    mass: [1.0]
    damping: [6.3]
    stiffness: [10.0]
    # Anti-compliance, F = F_g - J^T tau_ext (Section V).
    compliance_sign: -1.0
    # F_g = J^T tau_g at the nominal stance (gravity_feedforward_from_stance), per leg: the
    # 9.0 kg Snake Monster on six toes (14.7 N each), femur 0.127 m, the tibia 0.074 m out and
    # 0.185 m down at amplitude 0.6 rad (sim_bridge/plant/hexapod.py); the simulated flat stance
    # measures -0.62 (test_shapes_hexapod.py). Recompute from a stance sample on the robot.
    gravity_feedforward: [-0.62, -0.62, -0.62, -0.62, -0.62, -0.62]
    # Nominal leg amplitude 0.6 rad: pitch 1 at -0.6 rad (down), pitch 2 at +0.6 rad.
    amplitude: 0.6
    temporal_frequency: 0.0
    sigma_lower: [-1.2]
    sigma_upper: [1.2]
    joint_position_limit: 1.57
    joint_velocity_limit: 3.0

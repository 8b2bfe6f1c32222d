# Fig. 10 "Single Amplitude": centralized amplitude compliance over the whole body, in
# (A1, A2) as in Section IV-A: the serpenoid theta = kappa + A1 sin(eta s) + A2 cos(eta s) with the
# nominal A1 = A0 cos(omega t), A2 = -A0 sin(omega t), i.e. exactly A0 sin(eta s - omega t); kappa
# held. M, B, K are those of the windows (the paper: "controller constants held fixed").
# config/controllers/fig10_single_amplitude_a.yaml is the earlier variant compliant in A alone.
/**:
  ros__parameters:
    shape_family: serpenoid
    shape_joints: odd
    dynamics: dmp
    mass: [1.0]
    damping: [6.3]
    stiffness: [10.0]
    compliant_parameters: [A1, A2]
    offset: 0.0
    amplitude: 1.0           # the paper's A0 = 1; joint limits are +-1.57 rad on this snake
    spatial_frequency: 1.5
    temporal_frequency: 1.0
    joint_position_limit: 1.57
    joint_velocity_limit: 6.0
    # F_offset ("feed-forward frictional model", Section VI): measure it on open ground with
    # forcing.OffsetEstimator and set friction_offset, one value per shape parameter (unset:
    # zero; an empty list is left out because ROS parameter files cannot type it).

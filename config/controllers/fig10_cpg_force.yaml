# Fig. 10 "CPG with force (oscillator)", a named baseline; the paper's CPG with force is
# config/controllers/fig10_cpg_force_windows.yaml (nine windows fixed at the joints). Here: the CPG's
# amplitude dynamics driven by the nine-window controller's amplitude force,
# F_i = sin(phi_i) tau_ext_i - F_offset (windows fixed at the joints), with the nine-window
# M, B, K.
/**:
  ros__parameters:
    shape_family: cpg_force
    shape_joints: odd
    dynamics: dmp
    mass: [1.0]
    damping: [6.3]
    stiffness: [10.0]
    cpg_coupling: 4.0
    amplitude: 1.0           # the paper's A0 = 1; joint limits are +-1.57 rad on this snake
    spatial_frequency: 1.5
    temporal_frequency: 1.0
    joint_position_limit: 1.57
    joint_velocity_limit: 6.0
    # F_offset ("feed-forward frictional model", Section VI): measure it on open ground with
    # forcing.OffsetEstimator and set friction_offset, one value per shape parameter (unset:
    # zero; an empty list is left out because ROS parameter files cannot type it).

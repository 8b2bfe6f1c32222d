# A planner's request for a new nominal gait (the controller's sigma_0).
#
# Version 1, kept working: ShapeGoal (version 2) is keyed like ShapeState and also
# reaches torsional twists, per-leg and per-oscillator amplitudes. A GaitGoal sets
# all four gait parameters and keeps the window twists in force.
#
# The controller ramps to the new values at its configured rates and keeps the
# wave's phase continuous, so a goal never makes the commanded joints jump.
# Goals outside the controller's safety envelope are rejected as a whole; the
# reason is published on the controller's ~/gait_goal_status topic.

std_msgs/Header header

# Shape family the goal is meant for: 'serpenoid', 'windows', 'torsional_windows',
# 'hexapod_legs', 'learned', 'cpg' or 'cpg_force' (the controller's shape_family).
# Empty means "whatever is running"; a goal for another family than the running
# one is rejected.
string shape_family

# Serpenoid parameters, eq. (11): theta = kappa + A sin(eta s - omega t).
# Arc length s runs from 0 at the head joint to 2 pi at the tail joint.
float64 offset                 # kappa [rad]
float64 amplitude              # A [rad]
float64 spatial_frequency      # eta [rad per unit s], s in [0, 2 pi] over the body
float64 temporal_frequency     # omega [rad/s]

# Per-window nominal amplitudes A_j [rad] for windowed families, head first.
# Empty: every window takes `amplitude`. Otherwise its length must equal the
# number of windows.
float64[] window_amplitudes

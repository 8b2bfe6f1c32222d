# A planner's goal for the nominal gait, keyed like ShapeState (version 2 of GaitGoal).
#
# names[i] takes values[i]; a name the goal leaves out keeps the value of the goal in
# force, so one window's amplitude may change alone. The controller ramps to the new values
# at its configured rates and keeps the wave's phase continuous. A goal with a name the
# running shape does not take, a name twice, names and values of different lengths, or a
# value outside the safety envelope is rejected as a whole; the code and the reason are in
# the answer (GaitGoalStatus on ~/gait_goal_status, or the SetGait response).
#
# Names every family takes (units as in GaitGoal):
#   offset, amplitude, spatial_frequency, temporal_frequency
# Names of the running shape, as in ShapeState.names:
#   'windows': A1 .. AW, the window amplitudes [rad]
#   'torsional_windows': phi1 .. phiW, the window twists [rad, within +-pi], and
#     A1 .. AW, the window amplitudes [rad]
#   'hexapod_legs': leg1 .. leg6, the leg amplitudes [rad]
#   'cpg', 'cpg_force': r1 .. rN, the oscillator amplitudes [rad]
#   'serpenoid' and 'learned' take the gait parameters only.

std_msgs/Header header

# Shape family the goal is meant for: 'serpenoid', 'windows', 'torsional_windows',
# 'hexapod_legs', 'learned', 'cpg' or 'cpg_force'. Empty means "whatever is running"; a
# goal for another family than the running one is rejected.
string shape_family

string[] names
float64[] values

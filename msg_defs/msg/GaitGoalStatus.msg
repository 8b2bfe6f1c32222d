# The controller's answer to each goal it receives (GaitGoal, ShapeGoal or SetGait).

# Reason codes: the first rule a goal breaks.
uint8 ACCEPTED = 0
uint8 WRONG_FAMILY = 1         # the goal names another shape family than the running one
uint8 NON_FINITE = 2           # a value is NaN or infinite
uint8 MALFORMED = 3            # names and values of different lengths, or a name twice
uint8 UNKNOWN_NAME = 4         # a name the running shape does not take
uint8 WINDOW_COUNT = 5         # per-window values for another number of windows
uint8 AMPLITUDE = 6            # an amplitude outside [0, max_amplitude]
uint8 OFFSET = 7               # |offset| > max_offset
uint8 SPATIAL_FREQUENCY = 8    # spatial_frequency outside (0, max_spatial_frequency]
uint8 TEMPORAL_FREQUENCY = 9   # |temporal_frequency| > max_temporal_frequency
uint8 TWIST = 10               # a window twist outside [-pi, pi]
uint8 POSITION_LIMIT = 11      # |offset| + amplitude beyond the joint position limit
uint8 VELOCITY_LIMIT = 12      # amplitude * |omega| beyond the joint velocity limit

std_msgs/Header header
bool accepted
# One of the codes above (ACCEPTED when accepted).
uint8 code
# Why a goal was rejected, in words (empty when accepted).
string reason
# The GaitGoal as received (empty when the goal came as a ShapeGoal).
GaitGoal goal
# The ShapeGoal as received (empty when the goal came as a GaitGoal).
ShapeGoal shape_goal
# The goal in force after this answer, keyed: every name of the running shape whose value
# the goal fixes.
ShapeGoal in_force

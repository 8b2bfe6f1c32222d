# The controller's answer to each GaitGoal it receives.

std_msgs/Header header
bool accepted
# Why a goal was rejected (empty when accepted).
string reason
# The goal as received.
GaitGoal goal

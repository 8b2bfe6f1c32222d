# What the shape controller did in one control tick.

std_msgs/Header header

# Shape family running ('serpenoid', 'windows', ...).
string shape_family

# Names of the shape parameters sigma, e.g. ['kappa', 'A1', 'A2'] or
# ['A1', 'A2', 'A3']. Every array below is in this order.
string[] names

float64[] nominal              # sigma_0: the nominal shape parameters [rad or 1]
float64[] desired              # sigma_d: the compliant shape parameters [rad or 1]
float64[] desired_velocity     # d sigma_d / dt [1/s in the units of sigma]
float64[] external_force       # tau'_ext = J^T tau_ext, measured shape force [N m]
float64[] shape_force          # F_sigma: total forcing after offset, feed-forward, sign [N m]

# Phase of the carrier wave, omega t (wrapped to [0, 2 pi)) [rad].
float64 phase
# Stamp of the joint state whose efforts this tick integrated (zero before the first).
builtin_interfaces/Time feedback_stamp
# True while the watchdog holds the shape because joint feedback is stale.
bool feedback_stale

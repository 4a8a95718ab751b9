# /inhand/outcome, once at the end: how the session ended (the fields of `inhand run --json`).
# Reached by the true grasp (the reached test).
bool success
uint64 seed
uint64 pushes_executed
# Plans made after the first.
uint64 replans
# In-plane distance of the true contact to p_d, metres.
float64 position_error_m
# |wrap(alpha - alpha_d)| of the true grasp, radians.
float64 angle_error_rad
# The final estimate against the true contact, metres, and angle, radians.
float64 estimate_error_m
float64 estimate_error_rad
# reached, regrasp_needed, no_plan, max_pushes, perception_failed or object_lost.
string verdict
# Registered estimates compared with the simulator's truth, and how many had the truth inside
# the chi-square(3) 99 % bound of their covariance (0 and 0 without a truth; absent in
# recordings made before these fields existed).
uint64 estimates_checked
uint64 estimates_covered
# For each frame the loop segmented an object view from, the fraction of the view's points read
# from pixels the simulator drew the robot in (empty without a simulator; absent in recordings
# made before this field existed).
float64[] robot_point_fractions
# Each registered estimate's error against the simulator's truth, in order (the trusted
# estimates; not a first view that defined the model): the in-plane contact distance, metres,
# and the angle's, radians
# (empty without a simulator; absent in recordings made before these fields existed).
float64[] registered_errors_m
float64[] registered_errors_rad

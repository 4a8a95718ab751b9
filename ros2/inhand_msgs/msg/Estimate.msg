# The grasp estimate of one loop cycle.
inhand_msgs/Grasp grasp
# One-sigma position uncertainty, metres.
float64 position_sigma_m
# One-sigma angle uncertainty, radians.
float64 angle_sigma_rad
# The registration; empty for the first view, which defines the model.
inhand_msgs/Registration[<=1] icp
# Points in the fused model after this view.
uint64 model_points
# Timestamps of the frames this estimate used, seconds.
float64[] frame_times

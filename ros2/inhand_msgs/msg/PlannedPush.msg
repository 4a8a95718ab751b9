# One push of a plan (paper, section IV), 2-D values in the sliding-plane frame of the task.
# "rotation" or "translation".
string kind
# Object frame, metres.
float64[3] push_point
# The pusher's unit motion relative to the grasping gripper, object axes.
float64[3] push_direction
# Finger rotation, radians: one value for a rotation, empty for a translation.
float64[<=1] rotation
# Contact translation (dx, dy), metres: two values for a translation, empty for a rotation.
float64[<=2] translation
# The planned grasp before the push: contact (metres) and angle (radians).
float64[2] contact_before
float64 angle_before

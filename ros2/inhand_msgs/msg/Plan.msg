# A plan made during a loop cycle.
inhand_msgs/PlannedPush[] pushes
# The planned final contact (metres) and angle (radians).
float64[2] final_contact
float64 final_angle

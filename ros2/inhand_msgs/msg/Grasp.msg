# A planar grasp c = <p, alpha> (paper, section III) and the object pose it comes from.
# p, in the sliding-plane frame of the task (origin p0), metres.
float64[2] contact
# alpha, radians.
float64 angle
# The object's pose in the grasping fingertip frame F.
geometry_msgs/Pose object_in_fingertip

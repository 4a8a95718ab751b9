# /inhand/step, one per loop cycle: observe, estimate, then stop or re-plan and push.
# Cycle index, from 0.
uint64 step
# Session clock at the end of the observation, seconds.
float64 time
# The grasp estimate; empty when perception failed this cycle.
inhand_msgs/Estimate[<=1] estimate
# The simulator's true grasp; empty when not known (a real robot).
inhand_msgs/Grasp[<=1] truth
# The plan made from the estimate; empty when the loop stopped or did not re-plan.
inhand_msgs/Plan[<=1] plan
# The push executed after the plan.
inhand_msgs/ExecutedPush[<=1] push
# What the loop decided ("push", "reached", "look: ...", ...).
string decision
# Push points (object frame, metres) the plan avoided because the pusher could not reach them.
geometry_msgs/Point[] avoided

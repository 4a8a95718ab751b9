# The push executed after a cycle's plan, and what the controller reported.
# Index of the push in the cycle's plan.
uint64 plan_index
inhand_msgs/PlannedPush push
# The controller's report, one entry per motion step (approach, guarded approach, push, retreat).
string[] report
# False: the push was not attempted (unreachable).
bool executed

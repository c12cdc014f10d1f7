# The space-time path a robot's goto_waypoint interface received from nav_multirobot and is about
# to execute; every path executor keeps the latest path of every robot to stay in plan order.
time stamp
string robot_name
int32 action_id
PathStep[] steps

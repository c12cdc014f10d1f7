# A robot reached one cell (step) of its planned path.
string robot_name
int32 x
int32 y
int32 step

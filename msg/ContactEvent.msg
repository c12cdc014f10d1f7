# A contact between two bodies in the simulator (robot-robot or robot-wall).
time stamp
string body_a
string body_b
geometry_msgs/Point position
float64 penetration

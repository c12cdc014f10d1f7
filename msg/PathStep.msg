# One step of a space-time path planned by nav_multirobot.
uint8 FORWARD=0
uint8 TURN_LEFT=1
uint8 TURN_RIGHT=2
uint8 WAIT=3
uint8 move
int32 step
int32 x
int32 y
# 0 = +x (east), 1 = +y (north), 2 = -x (west), 3 = -y (south)
int32 heading
# world pose at this step (cell centre and heading for the grid backend)
geometry_msgs/Pose2D pose
# planned time of this step in seconds from the path's time origin
float64 time

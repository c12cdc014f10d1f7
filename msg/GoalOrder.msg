# One goal order of the mission (rosplan_mission ~add_goals) and where it is in its life:
# queued -> planned -> running -> achieved, or failed (with the reason) from any of them.
int32 id
string[] goals        # PDDL atoms that must all hold, "(robot_at robot1 wp3)"
int32 priority        # higher is planned first
string state          # queued, planned, running, achieved or failed
string reason         # why it failed, or why it was last given back to the queue
int32 plan            # the plan it was last planned in (-1: none yet)
int32 attempts        # plans it was part of
float64 received      # ROS time it arrived (s)
float64 deadline      # ROS time by which it must be achieved (0: none)
float64 finished      # ROS time it was achieved or failed (0: still open)

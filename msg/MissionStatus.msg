# One attempt of the automatic mission loop (rosplan_mission), published latched on ~status.
int32 attempt
string stage          # problem, planning, parsing or dispatch: the stage reached
bool ok               # the stage reached succeeded (for dispatch: every action completed)
bool goal_achieved
bool final            # no further attempt follows
int32 replans
string detail         # why it failed, or "plan executed"
GoalOrder[] goals     # every goal order of ~add_goals and its state (empty without orders)

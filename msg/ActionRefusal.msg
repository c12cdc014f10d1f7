# Why an action interface did not take a dispatch of an action name it serves (addressed to
# another robot, a parameter missing, a duplicate), published on the "action_refusals" topic
# beside the dispatch topic, so the dispatcher can say who saw an action that nobody accepted.
int32 plan_id
int32 action_id
string action_name
string interface    # the refusing node
string robot        # the robot it serves
string verdict      # other robot, incomplete, duplicate
string reason

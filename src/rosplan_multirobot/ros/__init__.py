"""ROS glue: translate messages and call the pure cores. The only place (with scripts/) importing rospy."""
from rosplan_multirobot.ros.adapters.log_limit import escape_node_logs

# Every node of the package logs through rospy's 'rosout' logger: escaping there covers every line.
escape_node_logs()

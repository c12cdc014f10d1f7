"""What nodes share to reach ROS: the knowledge-base client, node contexts and parameters, liveness,
log limits, topic names, clocks, publishers. No module here defines a node."""

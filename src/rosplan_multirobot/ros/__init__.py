"""ROS glue: translate messages and call the pure cores. The only place (with scripts/) importing rospy."""

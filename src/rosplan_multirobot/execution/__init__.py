"""Path execution without ROS: the odometry-only controller and the synchronisation rule that
keeps robots in the order the space-time plan gave them."""

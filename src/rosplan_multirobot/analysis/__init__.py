"""Run analysis without ROS: read a recorded bag (rosbags), compute metrics, draw plots."""

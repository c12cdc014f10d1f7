"""Robot-side action rules without ROS: which dispatched action a robot's node executes, how the
operator's effects are grounded for the knowledge base, and simulated action durations."""

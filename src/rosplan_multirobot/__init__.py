"""ROSPlan-compatible multirobot planning, dispatch and navigation; rospy only in ros/."""

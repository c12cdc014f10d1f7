<?xml version="1.0"?>
<package format="3">
  <name>rosplan_planning_system</name>
  <version>0.1.0</version>
  <description>
    ROSPlan's planning system package name: its node types (problemInterface, the planner interfaces, pddl_simple_plan_parser, pddl_esterel_plan_parser, pddl_simple_plan_dispatcher, pddl_esterel_plan_dispatcher, online_plan_dispatcher) and launch files (interfaced_planning_system.launch and launch/includes/) with ROSPlan master's names and arguments, run by rosplan_multirobot's nodes.
  </description>
  <maintainer email="maintainers@rosplan-multirobot.org">rosplan_multirobot maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <!-- the executables are wrappers that exec rosplan_multirobot's nodes -->
  <exec_depend>rosplan_multirobot</exec_depend>
  <exec_depend>rosplan_dispatch_msgs</exec_depend>
  <exec_depend>rosplan_knowledge_msgs</exec_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>roslib</exec_depend>
</package>

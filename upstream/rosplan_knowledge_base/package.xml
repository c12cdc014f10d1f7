<?xml version="1.0"?>
<package format="3">
  <name>rosplan_knowledge_base</name>
  <version>0.1.0</version>
  <description>
    ROSPlan's knowledge base package name: its knowledgeBase node type and rosplan_knowledge_base.launch, run by rosplan_multirobot's knowledge base (the same services, parameters and types), so launch files and tests written for ROSPlan start this project's node unchanged.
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

<?xml version="1.0"?>
<package format="3">
  <name>rosplan_knowledge_msgs</name>
  <version>0.1.0</version>
  <description>
    ROSPlan's knowledge types (KnowledgeItem, the domain formula and expression types, StatusUpdate
    and the knowledge base's services) under ROSPlan's package name, field for field as ROSPlan
    master's (the RDDL services left out) so their md5sums are master's.
  </description>
  <maintainer email="maintainers@rosplan-multirobot.org">rosplan_multirobot maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <depend>std_msgs</depend>
  <depend>diagnostic_msgs</depend>
  <build_export_depend>message_runtime</build_export_depend>
  <exec_depend>message_runtime</exec_depend>
</package>

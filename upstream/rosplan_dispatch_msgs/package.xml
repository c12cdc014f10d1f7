<?xml version="1.0"?>
<package format="3">
  <name>rosplan_dispatch_msgs</name>
  <version>0.1.0</version>
  <description>
    ROSPlan's plan dispatch types (ActionDispatch, ActionFeedback, CompletePlan, EsterelPlan, the
    planning, parsing and dispatch services, the Plan and NonBlockingDispatch actions) under
    ROSPlan's package name, field for field as ROSPlan master's so their md5sums are master's:
    the rosplan_multirobot nodes and ROSPlan's own clients talk on the same topics and services.
  </description>
  <maintainer email="maintainers@rosplan-multirobot.org">rosplan_multirobot maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <depend>std_msgs</depend>
  <depend>diagnostic_msgs</depend>
  <depend>actionlib_msgs</depend>
  <build_export_depend>message_runtime</build_export_depend>
  <exec_depend>message_runtime</exec_depend>
</package>

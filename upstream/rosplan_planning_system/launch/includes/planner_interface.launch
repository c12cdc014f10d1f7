<?xml version="1.0"?>
<launch>
  <!-- ROSPlan master's includes/planner_interface.launch: same arguments; the node type is
       planner_interface (popf_planner_interface, lpg_planner_interface, ff_planner_interface,
       ...: every PDDL one runs this project's planner interface, which reads the plan format
       from the planner's output). -->
  <arg name="node_name" default="rosplan_planner_interface"/>
  <arg name="use_problem_topic" default="true"/>
  <arg name="problem_topic" default="/rosplan_problem_interface/problem_instance"/>
  <arg name="planner_topic" default="planner_output"/>
  <arg name="domain_path" default="$(find rosplan_multirobot)/domains/doors/domain.pddl"/>
  <arg name="problem_path" default="$(env ROS_HOME)/interfaced_planning_system/problem.pddl"/>
  <arg name="data_path" default="$(env ROS_HOME)/interfaced_planning_system/"/>
  <arg name="planner_command" default="portfolio"/>
  <arg name="planner_interface" default="popf_planner_interface"/>

  <node name="$(arg node_name)" pkg="rosplan_planning_system" type="$(arg planner_interface)" respawn="false" output="screen">
    <param name="use_problem_topic" value="$(arg use_problem_topic)"/>
    <param name="problem_topic" value="$(arg problem_topic)"/>
    <param name="planner_topic" value="$(arg planner_topic)"/>
    <param name="domain_path" value="$(arg domain_path)"/>
    <param name="problem_path" value="$(arg problem_path)"/>
    <param name="data_path" value="$(arg data_path)"/>
    <param name="planner_command" value="$(arg planner_command)"/>
  </node>
</launch>

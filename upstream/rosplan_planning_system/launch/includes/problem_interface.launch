<?xml version="1.0"?>
<launch>
  <!-- ROSPlan master's includes/problem_interface.launch: same arguments, node type
       problemInterface (this project's problem interface; planning_language PDDL only). -->
  <arg name="node_name" default="rosplan_problem_interface"/>
  <arg name="knowledge_base" default="rosplan_knowledge_base"/>
  <arg name="domain_path" default="$(find rosplan_multirobot)/domains/doors/domain.pddl"/>
  <arg name="problem_path" default="$(env ROS_HOME)/interfaced_planning_system/problem.pddl"/>
  <arg name="problem_topic" default="problem_instance"/>
  <arg name="planning_language" default="PDDL"/>

  <node name="$(arg node_name)" pkg="rosplan_planning_system" type="problemInterface" respawn="false" output="screen">
    <param name="knowledge_base" value="$(arg knowledge_base)"/>
    <param name="domain_path" value="$(arg domain_path)"/>
    <param name="problem_path" value="$(arg problem_path)"/>
    <param name="problem_topic" value="$(arg problem_topic)"/>
    <param name="planning_language" value="$(arg planning_language)"/>
  </node>
</launch>

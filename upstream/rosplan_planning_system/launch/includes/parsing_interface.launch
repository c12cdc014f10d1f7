<?xml version="1.0"?>
<launch>
  <!-- ROSPlan master's includes/parsing_interface.launch: same arguments, node type
       pddl_esterel_plan_parser (this project's parsing interface: the CompletePlan on plan_topic,
       the EsterelPlan on ~plan_graph). data_path is this file's addition (default empty: the
       plans parse_plan_from_file may read are those beside the problem and the domain). -->
  <arg name="node_name" default="rosplan_parsing_interface"/>
  <arg name="knowledge_base" default="rosplan_knowledge_base"/>
  <arg name="epsilon_time" default="0.01"/>
  <arg name="planner_topic" default="/rosplan_planner_interface/planner_output"/>
  <arg name="plan_topic" default="complete_plan"/>
  <arg name="data_path" default=""/>

  <node name="$(arg node_name)" pkg="rosplan_planning_system" type="pddl_esterel_plan_parser" respawn="false" output="screen">
    <param name="knowledge_base" value="$(arg knowledge_base)"/>
    <param name="epsilon_time" value="$(arg epsilon_time)"/>
    <param name="planner_topic" value="$(arg planner_topic)"/>
    <param name="plan_topic" value="$(arg plan_topic)"/>
    <param name="data_path" value="$(arg data_path)"/>
  </node>
</launch>

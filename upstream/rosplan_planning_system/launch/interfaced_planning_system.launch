<?xml version="1.0"?>
<launch>
  <!-- ROSPlan master's interfaced_planning_system.launch: the same arguments, node names,
       includes and node types (knowledgeBase, problemInterface, the planner interface named by
       planner_interface, pddl_esterel_plan_parser, pddl_esterel_plan_dispatcher), each run by this
       project's node (rosplan_multirobot.ros.adapters.upstream_nodes). Differences: the defaults point into
       rosplan_multirobot (the doors domain, files under ROS_HOME) because master's point into
       rosplan_planning_system/test and its own POPF binary; the default planner_command is this
       project's portfolio (any command with DOMAIN and PROBLEM works, e.g.
       "timeout 10 /path/to/popf DOMAIN PROBLEM"). -->

  <!-- pddl domain path -->
  <arg name="domain_path" default="$(find rosplan_multirobot)/domains/doors/domain.pddl"/>
  <!-- load a particular initial state into the knowledge base at start-up (optional) -->
  <arg name="problem_path" default=""/>
  <!-- the automatically generated problem is written here -->
  <arg name="autom_gen_problem_path" default="$(env ROS_HOME)/interfaced_planning_system/problem.pddl"/>
  <!-- the planner writes its output here -->
  <arg name="data_path" default="$(env ROS_HOME)/interfaced_planning_system/"/>
  <!-- use problem.pddl or receive the problem from the problem interface's topic -->
  <arg name="use_problem_topic" default="true"/>
  <!-- the command line that runs the planner -->
  <arg name="planner_command" default="portfolio"/>
  <!-- the planner interface's node type (every PDDL one is the same node here) -->
  <arg name="planner_interface" default="popf_planner_interface"/>

  <!-- knowledge base -->
  <node name="rosplan_knowledge_base" pkg="rosplan_knowledge_base" type="knowledgeBase" respawn="false" output="screen">
    <param name="domain_path" value="$(arg domain_path)"/>
    <param name="problem_path" value="$(arg problem_path)"/>
    <!-- conditional planning flag: only false is supported -->
    <param name="use_unknowns" value="false"/>
  </node>

  <!-- problem generation -->
  <include file="$(find rosplan_planning_system)/launch/includes/problem_interface.launch">
    <arg name="knowledge_base" value="rosplan_knowledge_base"/>
    <arg name="domain_path" value="$(arg domain_path)"/>
    <arg name="problem_path" value="$(arg autom_gen_problem_path)"/>
    <arg name="problem_topic" value="problem_instance"/>
  </include>

  <!-- planner interface -->
  <include file="$(find rosplan_planning_system)/launch/includes/planner_interface.launch">
    <arg name="use_problem_topic" value="$(arg use_problem_topic)"/>
    <arg name="problem_topic" value="/rosplan_problem_interface/problem_instance"/>
    <arg name="planner_topic" value="planner_output"/>
    <arg name="domain_path" value="$(arg domain_path)"/>
    <arg name="problem_path" value="$(arg autom_gen_problem_path)"/>
    <arg name="data_path" value="$(arg data_path)"/>
    <arg name="planner_command" value="$(arg planner_command)"/>
    <arg name="planner_interface" value="$(arg planner_interface)"/>
  </include>

  <!-- plan parsing -->
  <include file="$(find rosplan_planning_system)/launch/includes/parsing_interface.launch">
    <arg name="knowledge_base" value="rosplan_knowledge_base"/>
    <arg name="planner_topic" value="/rosplan_planner_interface/planner_output"/>
    <arg name="plan_topic" value="complete_plan"/>
    <!-- not passed by master's file: where parse_plan_from_file may read plans (this project's rule) -->
    <arg name="data_path" value="$(arg data_path)"/>
  </include>

  <!-- plan dispatch -->
  <include file="$(find rosplan_planning_system)/launch/includes/dispatch_interface.launch">
    <arg name="knowledge_base" value="rosplan_knowledge_base"/>
    <arg name="plan_topic" value="/rosplan_parsing_interface/complete_plan"/>
    <arg name="action_dispatch_topic" value="action_dispatch"/>
    <arg name="action_feedback_topic" value="action_feedback"/>
  </include>
</launch>

<?xml version="1.0"?>
<launch>
  <!-- ROSPlan's interfaced_planning_system.launch with upstream's argument names: the knowledge
       base, problem interface, planner interface, parsing interface and plan dispatcher, wired
       with upstream's topic and parameter names (relative topics are the nodes' private ones:
       the dispatcher publishes /rosplan_plan_dispatcher/action_dispatch and listens to
       /rosplan_plan_dispatcher/action_feedback, as upstream's action interfaces expect).
       Deliberate differences: the defaults point into this package (the doors domain, files
       under ROS_HOME), the default planner is the portfolio of Kairos and LPG-td (upstream's points to a POPF binary of its
       own package), and planner_interface is accepted but has no effect (one planner interface
       runs any planner_command). The parser and the dispatcher read the domain from the
       knowledge base (its domain_path), as upstream's do. -->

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
  <!-- the command line that runs the planner: portfolio (the default), a template (lpg,
       lpg_first, lpg_bounded, kairos, kairos_first, popf) or any command with DOMAIN and
       PROBLEM, e.g. "timeout 10 /path/to/popf DOMAIN PROBLEM" -->
  <arg name="planner_command" default="portfolio"/>
  <!-- accepted for upstream's launch files; this package has one planner interface -->
  <arg name="planner_interface" default="popf_planner_interface"/>
  <!-- the dispatcher: upstream's default is its Esterel (plan graph) dispatcher, here "graph";
       any mode of rosplan_plan_dispatcher (multirobot, concurrent_timed, ...) -->
  <arg name="dispatch_mode" default="graph"/>
  <arg name="timeout_actions" default="false"/>
  <arg name="action_timeout_fraction" default="0"/>

  <!-- knowledge base -->
  <node name="rosplan_knowledge_base" pkg="rosplan_multirobot" type="rosplan_knowledge_base" respawn="false" output="screen">
    <param name="domain_path" value="$(arg domain_path)"/>
    <param name="problem_path" value="$(arg problem_path)"/>
    <!-- conditional planning flag of upstream's knowledge base: only false is supported -->
    <param name="use_unknowns" value="false"/>
  </node>

  <!-- problem generation -->
  <node name="rosplan_problem_interface" pkg="rosplan_multirobot" type="rosplan_problem_interface" respawn="false" output="screen">
    <param name="knowledge_base" value="rosplan_knowledge_base"/>
    <param name="domain_path" value="$(arg domain_path)"/>
    <param name="problem_path" value="$(arg autom_gen_problem_path)"/>
    <param name="problem_topic" value="problem_instance"/>
  </node>

  <!-- planner interface -->
  <node name="rosplan_planner_interface" pkg="rosplan_multirobot" type="rosplan_planner_interface" respawn="false" output="screen">
    <param name="use_problem_topic" value="$(arg use_problem_topic)"/>
    <param name="problem_topic" value="/rosplan_problem_interface/problem_instance"/>
    <param name="planner_topic" value="planner_output"/>
    <param name="domain_path" value="$(arg domain_path)"/>
    <param name="problem_path" value="$(arg autom_gen_problem_path)"/>
    <param name="data_path" value="$(arg data_path)"/>
    <param name="planner_command" value="$(arg planner_command)"/>
  </node>

  <!-- plan parsing -->
  <node name="rosplan_parsing_interface" pkg="rosplan_multirobot" type="rosplan_parsing_interface" respawn="false" output="screen">
    <param name="knowledge_base" value="rosplan_knowledge_base"/>
    <param name="planner_topic" value="/rosplan_planner_interface/planner_output"/>
    <param name="plan_topic" value="complete_plan"/>
    <param name="data_path" value="$(arg data_path)"/>
  </node>

  <!-- plan dispatch -->
  <node name="rosplan_plan_dispatcher" pkg="rosplan_multirobot" type="rosplan_plan_dispatcher" respawn="false" output="screen">
    <param name="knowledge_base" value="rosplan_knowledge_base"/>
    <param name="plan_topic" value="/rosplan_parsing_interface/complete_plan"/>
    <param name="action_dispatch_topic" value="action_dispatch"/>
    <param name="action_feedback_topic" value="action_feedback"/>
    <param name="dispatch_mode" value="$(arg dispatch_mode)"/>
    <param name="timeout_actions" value="$(arg timeout_actions)"/>
    <param name="action_timeout_fraction" value="$(arg action_timeout_fraction)"/>
  </node>
</launch>

<launch>
  <!-- ROSPlan's planner and parsing interfaces. planner: portfolio (default: Kairos's first
       plan and LPG-td's bounded quality search side by side, the shorter valid plan wins),
       lpg (LPG-td -quality), lpg_first (LPG-td -n 1), lpg_bounded, kairos, kairos_first, popf,
       or a full command line with DOMAIN and PROBLEM. -->
  <arg name="domain_path" default="$(find rosplan_multirobot)/domains/doors/domain.pddl"/>
  <arg name="problem_path" default="$(find rosplan_multirobot)/domains/doors/sim1.pddl"/>
  <arg name="planner" default="portfolio"/>
  <arg name="planner_timeout" default="60"/>
  <arg name="data_path" default="$(env ROS_HOME)/rosplan_data"/>
  <arg name="use_problem_topic" default="false"/>
  <!-- directories (':'-separated) parse_plan_from_file may read besides data_path and the
       problem's and domain's directories -->
  <arg name="plan_roots" default=""/>
  <node pkg="rosplan_multirobot" type="rosplan_planner_interface" name="rosplan_planner_interface" output="screen">
    <param name="domain_path" value="$(arg domain_path)"/>
    <param name="problem_path" value="$(arg problem_path)"/>
    <param name="data_path" value="$(arg data_path)"/>
    <param name="planner_command" value="$(arg planner)"/>
    <param name="planner_timeout" value="$(arg planner_timeout)"/>
  </node>
  <node pkg="rosplan_multirobot" type="rosplan_parsing_interface" name="rosplan_parsing_interface" output="screen">
    <param name="domain_path" value="$(arg domain_path)"/>
    <param name="problem_path" value="$(arg problem_path)"/>
    <param name="use_problem_topic" value="$(arg use_problem_topic)"/>
    <param name="data_path" value="$(arg data_path)"/>
    <param name="plan_roots" value="$(arg plan_roots)"/>
    <param name="planner_topic" value="/rosplan_planner_interface/planner_output"/>
  </node>
</launch>

<launch>
  <!-- The whole planning system: KB + problem interface, planner + parser, dispatcher, mission loop.
       Call /rosplan_mission/run_mission; attempts are published on /rosplan_mission/status. -->
  <arg name="domain_path" default="$(find rosplan_multirobot)/domains/doors/domain.pddl"/>
  <arg name="problem_path" default="$(find rosplan_multirobot)/domains/doors/sim1.pddl"/>
  <arg name="generated_problem_path" default="$(env ROS_HOME)/problem.pddl"/>
  <arg name="planner" default="portfolio"/>
  <arg name="dispatch_mode" default="multirobot"/>
  <arg name="apply_effects" default="false"/>
  <arg name="max_replans" default="3"/>
  <!-- wall seconds the mission waits, after a failed plan, for the cancelled actions' feedback -->
  <arg name="cancel_wait" default="5.0"/>
  <arg name="data_path" default="$(env ROS_HOME)/rosplan_data"/>
  <arg name="action_timeout_factor" default="2.0"/>
  <!-- nodes whose death ends a running plan at once (space-separated, e.g. /nav_multirobot) -->
  <arg name="required_nodes" default=""/>
  <arg name="robot_param_key" default="v"/>
  <!-- the mission's robots (instances of robot_type) and where they are (location_predicate
       facts): robots at no waypoint are left out of a replan -->
  <arg name="robot_type" default="robot"/>
  <arg name="location_predicate" default="robot_at"/>
  <!-- the robots by name (space-separated; empty: the instances of robot_type) -->
  <arg name="robots" default=""/>
  <!-- goal orders (~add_goals) spliced into the running plan; false: they wait for it to end -->
  <arg name="splice_goals" default="true"/>
  <include file="$(find rosplan_multirobot)/launch/knowledge_base.launch">
    <arg name="domain_path" value="$(arg domain_path)"/>
    <arg name="problem_path" value="$(arg problem_path)"/>
    <arg name="generated_problem_path" value="$(arg generated_problem_path)"/>
  </include>
  <include file="$(find rosplan_multirobot)/launch/planning.launch">
    <arg name="domain_path" value="$(arg domain_path)"/>
    <arg name="problem_path" value="$(arg generated_problem_path)"/>
    <arg name="planner" value="$(arg planner)"/>
    <arg name="data_path" value="$(arg data_path)"/>
  </include>
  <include file="$(find rosplan_multirobot)/launch/dispatch.launch">
    <arg name="domain_path" value="$(arg domain_path)"/>
    <arg name="dispatch_mode" value="$(arg dispatch_mode)"/>
    <arg name="apply_effects" value="$(arg apply_effects)"/>
    <arg name="action_timeout_factor" value="$(arg action_timeout_factor)"/>
    <arg name="robot_param_key" value="$(arg robot_param_key)"/>
    <arg name="required_nodes" value="$(arg required_nodes)"/>
  </include>
  <node pkg="rosplan_multirobot" type="rosplan_mission" name="rosplan_mission" output="screen">
    <param name="max_replans" value="$(arg max_replans)"/>
    <param name="cancel_wait" value="$(arg cancel_wait)"/>
    <param name="plan_path" value="$(arg data_path)/plan.pddl"/>
    <param name="robot_type" value="$(arg robot_type)"/>
    <param name="location_predicate" value="$(arg location_predicate)"/>
    <param name="robots" value="$(arg robots)"/>
    <param name="splice_goals" value="$(arg splice_goals)"/>
  </node>
</launch>

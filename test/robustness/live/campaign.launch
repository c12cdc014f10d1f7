<launch>
  <!-- The stack bench/robustness.py runs its live corpus against: the knowledge base on seed
       simulation 1 (every refusal logged), the planning nodes, the world server and
       nav_multirobot on the doors world. -->
  <node pkg="rosplan_multirobot" type="rosplan_knowledge_base" name="rosplan_knowledge_base" output="log">
    <param name="domain_path" value="$(find rosplan_multirobot)/domains/doors/domain.pddl"/>
    <param name="problem_path" value="$(find rosplan_multirobot)/domains/doors/sim1.pddl"/>
    <param name="warning_burst" value="100000"/>
  </node>
  <node pkg="rosplan_multirobot" type="world_server" name="world_server" output="log">
    <param name="world" value="$(find rosplan_multirobot)/worlds/doors.yaml"/>
  </node>
  <!-- the planning nodes of dispatch.test (dispatch_cases.py): everything a request may write
       lives under run_dir -->
  <arg name="run_dir" default="$(env ROS_HOME)/robustness_campaign"/>
  <arg name="domain" default="$(find rosplan_multirobot)/domains/doors/domain.pddl"/>
  <node pkg="rosplan_multirobot" type="rosplan_problem_interface" name="rosplan_problem_interface" output="log">
    <param name="problem_path" value="$(arg run_dir)/problem/problem.pddl"/>
  </node>
  <node pkg="rosplan_multirobot" type="rosplan_planner_interface" name="rosplan_planner_interface" output="log">
    <param name="domain_path" value="$(arg domain)"/>
    <param name="problem_path" value="$(arg run_dir)/problem/problem.pddl"/>
    <param name="data_path" value="$(arg run_dir)/data/"/>
    <param name="planner_command" value="lpg_first"/>
  </node>
  <node pkg="rosplan_multirobot" type="rosplan_planner_interface" name="trusting_planner_interface" output="log">
    <param name="domain_path" value="$(arg domain)"/>
    <param name="problem_path" value="$(arg run_dir)/problem/problem.pddl"/>
    <param name="data_path" value="$(arg run_dir)/trusting/"/>
    <param name="planner_command" value="lpg_first"/>
    <param name="trust_requests" value="true"/>
  </node>
  <node pkg="rosplan_multirobot" type="rosplan_parsing_interface" name="rosplan_parsing_interface" output="log">
    <param name="domain_path" value="$(arg domain)"/>
    <param name="problem_path" value="$(arg run_dir)/problem/problem.pddl"/>
    <param name="plan_roots" value="$(arg run_dir)/plans:$(find rosplan_multirobot)/test/unit/data/plans"/>
  </node>
  <include file="$(find rosplan_multirobot)/launch/nav_multirobot.launch">
    <arg name="world" value="$(find rosplan_multirobot)/worlds/doors.yaml"/>
    <!-- the robots nav.test's nav serves: the nav cases name them (robot98/99 are unknown) -->
    <arg name="robots" value="[robot1, robot77]"/>
  </include>
</launch>

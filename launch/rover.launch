<launch>
  <!-- Rovers (domains/rover): 3 rovers, simulated actions. The operators have numeric
       effects (battery, samples), which only the dispatcher applies (~apply_effects): the robots
       report feedback only.
       No simulator bodies: bullet_sim with no robots is only the clock (real_time_factor). -->
  <!-- server: this host runs the server side (launch/server.launch, the mission runner);
       robots: the robot groups it runs, all, none or a list ("rover1").
       Defaults: one host runs everything; docs/deployment.md splits a run across hosts. -->
  <arg name="server" default="true"/>
  <arg name="robots" default="all"/>
  <!-- robot_host: per_robot, one group of nodes per robot; fleet, one fleet_host process runs
       the nodes of every robot this host runs (launch/fleet_host.launch) -->
  <arg name="robot_host" default="per_robot"/>
  <arg name="dispatch_mode" default="multirobot"/>
  <arg name="real_time_factor" default="1.0"/>
  <arg name="duration_noise" default="0.0"/>
  <arg name="record" default="false"/>
  <!-- RViz with rviz/fleet.rviz (launch/rviz.launch) -->
  <arg name="rviz" default="false"/>
  <arg name="bag" default="$(env ROS_HOME)/rover_$(anon p).bag"/>
  <arg name="autostart" default="true"/>
  <arg name="result_file" default=""/>
  <arg name="planner" default="portfolio"/>
  <arg name="fail_count" default="0"/>
  <arg name="action_timeout_factor" default="3.0"/>
  <arg name="max_replans" default="3"/>
  <arg name="domain" default="$(find rosplan_multirobot)/domains/rover/domain.pddl"/>
  <arg name="problem" default="$(find rosplan_multirobot)/domains/rover/problem.pddl"/>
  <arg name="generated_problem_path" default="$(env ROS_HOME)/rover_$(anon p)_problem.pddl"/>
  <arg name="data_path" default="$(env ROS_HOME)/rover_$(anon p)_data"/>

  <include if="$(arg server)" file="$(find rosplan_multirobot)/launch/server.launch">
    <arg name="domain" value="$(arg domain)"/>
    <arg name="problem" value="$(arg problem)"/>
    <arg name="sim_robots" value="[]"/>
    <arg name="real_time_factor" value="$(arg real_time_factor)"/>
    <arg name="nav" value="false"/>
    <arg name="world_server" value="false"/>
    <arg name="planner" value="$(arg planner)"/>
    <arg name="dispatch_mode" value="$(arg dispatch_mode)"/>
    <arg name="robot_param_key" value="rover"/>
    <arg name="apply_effects" value="true"/>
    <arg name="max_replans" value="$(arg max_replans)"/>
    <arg name="generated_problem_path" value="$(arg generated_problem_path)"/>
    <arg name="data_path" value="$(arg data_path)"/>
    <arg name="action_timeout_factor" value="$(arg action_timeout_factor)"/>
    <arg name="record" value="$(arg record)"/>
    <arg name="bag" value="$(arg bag)"/>
  </include>
  <include if="$(eval robots == 'all' or 'rover1' in robots.split())"
           file="$(find rosplan_multirobot)/launch/robot.launch">
    <arg name="robot_host" value="$(arg robot_host)"/>
    <arg name="robot_name" value="rover1"/>
    <arg name="use_sim_time" value="$(eval '' if server else 'true')"/>
    <arg name="goto" value="false"/>
    <arg name="simulated_actions" value="move take-sample drop-sample take_image recharge"/>
    <arg name="robot_param_key" value="rover"/>
    <arg name="apply_effects" value="false"/>
    <arg name="duration_noise" value="$(arg duration_noise)"/>
    <arg name="seed" value="1"/>
    <arg name="fail_count" value="$(arg fail_count)"/>
  </include>
  <include if="$(eval robots == 'all' or 'rover2' in robots.split())"
           file="$(find rosplan_multirobot)/launch/robot.launch">
    <arg name="robot_host" value="$(arg robot_host)"/>
    <arg name="robot_name" value="rover2"/>
    <arg name="use_sim_time" value="$(eval '' if server else 'true')"/>
    <arg name="goto" value="false"/>
    <arg name="simulated_actions" value="move take-sample drop-sample take_image recharge"/>
    <arg name="robot_param_key" value="rover"/>
    <arg name="apply_effects" value="false"/>
    <arg name="duration_noise" value="$(arg duration_noise)"/>
    <arg name="seed" value="2"/>
    <arg name="fail_count" value="0"/>
  </include>
  <include if="$(eval robots == 'all' or 'rover3' in robots.split())"
           file="$(find rosplan_multirobot)/launch/robot.launch">
    <arg name="robot_host" value="$(arg robot_host)"/>
    <arg name="robot_name" value="rover3"/>
    <arg name="use_sim_time" value="$(eval '' if server else 'true')"/>
    <arg name="goto" value="false"/>
    <arg name="simulated_actions" value="move take-sample drop-sample take_image recharge"/>
    <arg name="robot_param_key" value="rover"/>
    <arg name="apply_effects" value="false"/>
    <arg name="duration_noise" value="$(arg duration_noise)"/>
    <arg name="seed" value="3"/>
    <arg name="fail_count" value="0"/>
  </include>
  <include if="$(eval robot_host == 'fleet' and robots != 'none')"
           file="$(find rosplan_multirobot)/launch/fleet_host.launch">
    <arg name="robots" value="$(eval 'rover1 rover2 rover3' if robots == 'all' else robots)"/>
  </include>
  <node if="$(eval autostart and server)" pkg="rosplan_multirobot" type="mission_runner" name="mission_runner"
        output="screen" required="true">
    <param name="wait_for" value="/rover1/simulated_action_interface/get_loggers /rover2/simulated_action_interface/get_loggers /rover3/simulated_action_interface/get_loggers"/>
    <param name="result_file" value="$(arg result_file)"/>
    <param name="start_wall_delay" value="$(eval 2.0 if record else 0.0)"/>
  </node>
  <include if="$(arg rviz)" file="$(find rosplan_multirobot)/launch/rviz.launch">
    <arg name="world" value=""/>
  </include>
</launch>

<launch>
  <!-- Seed simulation 1: two robots, two doors. KB + planning + dispatcher + mission loop,
       nav_multirobot, the Bullet simulator and one launch group per robot. autostart runs the
       mission at once and ends the launch when it is over (record:=true keeps a bag). -->
  <arg name="dispatch_mode" default="multirobot"/>
  <arg name="real_time_factor" default="1.0"/>
  <arg name="duration_noise" default="0.0"/>
  <arg name="record" default="false"/>
  <arg name="bag" default="$(env ROS_HOME)/sim1.bag"/>
  <arg name="autostart" default="true"/>
  <arg name="result_file" default=""/>
  <arg name="planner" default="lpg"/>
  <arg name="door_interface_type" default="door_interface"/>
  <arg name="max_linear_speed" default="0.5"/>
  <arg name="robot2_max_linear_speed" default="$(arg max_linear_speed)"/>
  <arg name="gui" default="false"/>
  <arg name="action_timeout_factor" default="4.0"/>
  <arg name="generated_problem_path" default="$(env ROS_HOME)/sim1_$(anon p)_problem.pddl"/>
  <arg name="data_path" default="$(env ROS_HOME)/sim1_$(anon p)_data"/>
  <arg name="path_timeout" default="30.0"/>
  <arg name="world" default="$(find rosplan_multirobot)/worlds/doors.yaml"/>
  <arg name="domain" default="$(find rosplan_multirobot)/domains/doors/domain.pddl"/>
  <arg name="problem" default="$(find rosplan_multirobot)/domains/doors/sim1.pddl"/>

  <include file="$(find rosplan_multirobot)/launch/bullet_sim.launch">
    <arg name="world" value="$(arg world)"/>
    <arg name="robots" value="[{name: robot1, waypoint: wp1}, {name: robot2, waypoint: wp0}]"/>
    <arg name="real_time_factor" value="$(arg real_time_factor)"/>
    <arg name="gui" value="$(arg gui)"/>
  </include>
  <!-- closed doors block paths until a door interface opens them (nav's ~set_door): no path
       may cut through door b while it is shut -->
  <include file="$(find rosplan_multirobot)/launch/nav_multirobot.launch">
    <arg name="world" value="$(arg world)"/>
    <arg name="robot_starts" value="{robot1: wp1, robot2: wp0}"/>
    <arg name="doors_passable" value="false"/>
  </include>
  <include file="$(find rosplan_multirobot)/launch/mission.launch">
    <arg name="domain_path" value="$(arg domain)"/>
    <arg name="problem_path" value="$(arg problem)"/>
    <arg name="planner" value="$(arg planner)"/>
    <arg name="dispatch_mode" value="$(arg dispatch_mode)"/>
    <!-- own file: other runs in the same ROS_HOME must not overwrite our problem -->
    <arg name="generated_problem_path" value="$(arg generated_problem_path)"/>
    <arg name="data_path" value="$(arg data_path)"/>
    <!-- goto_waypoint's real duration is the path's, not the PDDL's 10 s -->
    <arg name="action_timeout_factor" value="$(arg action_timeout_factor)"/>
  </include>
  <include file="$(find rosplan_multirobot)/launch/robot.launch">
    <arg name="robot_name" value="robot1"/>
    <arg name="world" value="$(arg world)"/>
    <arg name="initial_waypoint" value="wp1"/>
    <arg name="doors" value="true"/>
    <arg name="door_interface_type" value="$(arg door_interface_type)"/>
    <arg name="duration_noise" value="$(arg duration_noise)"/>
    <arg name="max_linear_speed" value="$(arg max_linear_speed)"/>
    <arg name="path_timeout" value="$(arg path_timeout)"/>
    <arg name="nav_door_service" value="/nav_multirobot/set_door"/>
    <arg name="seed" value="1"/>
  </include>
  <include file="$(find rosplan_multirobot)/launch/robot.launch">
    <arg name="robot_name" value="robot2"/>
    <arg name="world" value="$(arg world)"/>
    <arg name="initial_waypoint" value="wp0"/>
    <arg name="doors" value="true"/>
    <arg name="door_interface_type" value="$(arg door_interface_type)"/>
    <arg name="duration_noise" value="$(arg duration_noise)"/>
    <arg name="max_linear_speed" value="$(arg robot2_max_linear_speed)"/>
    <arg name="path_timeout" value="$(arg path_timeout)"/>
    <arg name="nav_door_service" value="/nav_multirobot/set_door"/>
    <arg name="seed" value="2"/>
  </include>
  <include if="$(arg record)" file="$(find rosplan_multirobot)/launch/record.launch">
    <arg name="bag" value="$(arg bag)"/>
  </include>
  <node if="$(arg autostart)" pkg="rosplan_multirobot" type="mission_runner" name="mission_runner"
        output="screen" required="true">
    <param name="wait_for" value="/nav_multirobot/plan_path /robot1/goto_waypoint_interface/get_loggers /robot2/goto_waypoint_interface/get_loggers"/>
    <param name="result_file" value="$(arg result_file)"/>
    <param name="start_wall_delay" value="$(eval 2.0 if record else 0.0)"/>
  </node>
</launch>

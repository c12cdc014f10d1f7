<launch>
  <!-- Simulation 1: two robots, two doors. The server side (launch/server.launch: KB,
       planning, dispatcher, mission loop, nav_multirobot, world server, the Bullet simulator)
       and one launch group per robot (launch/robot.launch). autostart runs the mission at once
       and ends the launch when it is over (record:=true keeps a bag). -->
  <!-- server: this host runs the server side (launch/server.launch, the mission runner);
       robots: the robot groups it runs, all, none or a list ("robot1").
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
  <arg name="bag" default="$(env ROS_HOME)/sim1.bag"/>
  <arg name="autostart" default="true"/>
  <arg name="result_file" default=""/>
  <arg name="planner" default="portfolio"/>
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

  <include if="$(arg server)" file="$(find rosplan_multirobot)/launch/server.launch">
    <arg name="world" value="$(arg world)"/>
    <arg name="domain" value="$(arg domain)"/>
    <arg name="problem" value="$(arg problem)"/>
    <arg name="sim_robots" value="[{name: robot1, waypoint: wp1}, {name: robot2, waypoint: wp0}]"/>
    <arg name="real_time_factor" value="$(arg real_time_factor)"/>
    <arg name="gui" value="$(arg gui)"/>
    <!-- closed doors block paths until a door interface opens them (nav's ~set_door): no path
         may cut through door b while it is shut -->
    <arg name="robot_starts" value="{robot1: wp1, robot2: wp0}"/>
    <arg name="doors_passable" value="false"/>
    <arg name="planner" value="$(arg planner)"/>
    <arg name="dispatch_mode" value="$(arg dispatch_mode)"/>
    <arg name="generated_problem_path" value="$(arg generated_problem_path)"/>
    <arg name="data_path" value="$(arg data_path)"/>
    <!-- goto_waypoint's real duration is the path's, not the PDDL's 10 s -->
    <arg name="action_timeout_factor" value="$(arg action_timeout_factor)"/>
    <arg name="record" value="$(arg record)"/>
    <arg name="bag" value="$(arg bag)"/>
  </include>
  <include if="$(eval robots == 'all' or 'robot1' in robots.split())"
           file="$(find rosplan_multirobot)/launch/robot.launch">
    <arg name="robot_host" value="$(arg robot_host)"/>
    <arg name="robot_name" value="robot1"/>
    <arg name="use_sim_time" value="$(eval '' if server else 'true')"/>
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
  <include if="$(eval robots == 'all' or 'robot2' in robots.split())"
           file="$(find rosplan_multirobot)/launch/robot.launch">
    <arg name="robot_host" value="$(arg robot_host)"/>
    <arg name="robot_name" value="robot2"/>
    <arg name="use_sim_time" value="$(eval '' if server else 'true')"/>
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
  <include if="$(eval robot_host == 'fleet' and robots != 'none')"
           file="$(find rosplan_multirobot)/launch/fleet_host.launch">
    <arg name="robots" value="$(eval 'robot1 robot2' if robots == 'all' else robots)"/>
  </include>
  <node if="$(eval autostart and server)" pkg="rosplan_multirobot" type="mission_runner" name="mission_runner"
        output="screen" required="true">
    <param name="wait_for" value="/nav_multirobot/plan_path /robot1/goto_waypoint_interface/get_loggers /robot2/goto_waypoint_interface/get_loggers"/>
    <param name="result_file" value="$(arg result_file)"/>
    <param name="start_wall_delay" value="$(eval 2.0 if record else 0.0)"/>
  </node>
  <include if="$(arg rviz)" file="$(find rosplan_multirobot)/launch/rviz.launch">
    <arg name="world" value="$(arg world)"/>
  </include>
</launch>

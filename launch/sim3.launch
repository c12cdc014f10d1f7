<launch>
  <!-- Simulation 3: staggered path requests, path planner only (no task planner).
       5 robots on the four-corridor map; sim3_requests sends each robot's goto_waypoint at its
       time (sim seconds after every node is up), so robots 3..5 join while 1 and 2 drive and
       are planned from the base time of nav_multirobot's reservation table. The knowledge base
       only serves the goto_waypoint operator's parameters (apply_effects false: no state). -->
  <!-- server: this host runs the server side (launch/server.launch, sim3_requests);
       robots: the robot groups it runs, all, none or a list ("robot1 robot2").
       Defaults: one host runs everything; docs/deployment.md splits a run across hosts. -->
  <arg name="server" default="true"/>
  <arg name="robots" default="all"/>
  <!-- robot_host: per_robot, one group of nodes per robot; fleet, one fleet_host process runs
       the nodes of every robot this host runs (launch/fleet_host.launch) -->
  <arg name="robot_host" default="per_robot"/>
  <arg name="real_time_factor" default="1.0"/>
  <!-- nav_multirobot's ~backend: grid (cells) or roadmap (OMPL roadmap, timed poses) -->
  <arg name="nav_backend" default="grid"/>
  <arg name="record" default="false"/>
  <!-- RViz with rviz/fleet.rviz (launch/rviz.launch) -->
  <arg name="rviz" default="false"/>
  <arg name="bag" default="$(env ROS_HOME)/sim3.bag"/>
  <arg name="autostart" default="true"/>
  <!-- end the launch once every robot has arrived or failed (a recorded run) -->
  <arg name="exit_when_done" default="false"/>
  <arg name="gui" default="false"/>
  <arg name="max_linear_speed" default="0.5"/>
  <arg name="path_timeout" default="80.0"/>
  <arg name="world" default="$(find rosplan_multirobot)/worlds/corridors.yaml"/>
  <arg name="domain" default="$(find rosplan_multirobot)/domains/doors/domain.pddl"/>
  <arg name="requests" default="[{t: 0, robot: robot1, from: wp1_1, to: wp8_3}, {t: 0, robot: robot2, from: wp8_1, to: wp3_5}, {t: 5, robot: robot3, from: wp1_5, to: wp8_4}, {t: 7, robot: robot4, from: wp5_7, to: wp2_1}, {t: 7, robot: robot5, from: wp9_2, to: wp2_2}]"/>

  <include if="$(arg server)" file="$(find rosplan_multirobot)/launch/server.launch">
    <arg name="world" value="$(arg world)"/>
    <arg name="domain" value="$(arg domain)"/>
    <arg name="problem" value=""/>
    <arg name="mission" value="false"/>
    <arg name="sim_robots" value="[{name: robot1, waypoint: wp1_1, heading: east}, {name: robot2, waypoint: wp8_1, heading: west}, {name: robot3, waypoint: wp1_5, heading: east}, {name: robot4, waypoint: wp5_7, heading: west}, {name: robot5, waypoint: wp9_2, heading: west}]"/>
    <arg name="real_time_factor" value="$(arg real_time_factor)"/>
    <arg name="gui" value="$(arg gui)"/>
    <arg name="publish_rate" value="20"/>
    <arg name="nav_backend" value="$(arg nav_backend)"/>
    <arg name="robot_starts" value="{robot1: wp1_1, robot2: wp8_1, robot3: wp1_5, robot4: wp5_7, robot5: wp9_2}"/>
    <arg name="record" value="$(arg record)"/>
    <arg name="bag" value="$(arg bag)"/>
  </include>
  <include if="$(eval robots == 'all' or 'robot1' in robots.split())"
           file="$(find rosplan_multirobot)/launch/robot.launch">
    <arg name="robot_host" value="$(arg robot_host)"/>
    <arg name="robot_name" value="robot1"/>
    <arg name="use_sim_time" value="$(eval '' if server else 'true')"/>
    <arg name="world" value="$(arg world)"/>
    <arg name="initial_waypoint" value="wp1_1"/>
    <arg name="initial_yaw" value="0"/>
    <arg name="apply_effects" value="false"/>
    <arg name="check_conditions" value="false"/>
    <arg name="max_linear_speed" value="$(arg max_linear_speed)"/>
    <arg name="block_timeout" value="60.0"/>
    <arg name="path_timeout" value="$(arg path_timeout)"/>
  </include>
  <include if="$(eval robots == 'all' or 'robot2' in robots.split())"
           file="$(find rosplan_multirobot)/launch/robot.launch">
    <arg name="robot_host" value="$(arg robot_host)"/>
    <arg name="robot_name" value="robot2"/>
    <arg name="use_sim_time" value="$(eval '' if server else 'true')"/>
    <arg name="world" value="$(arg world)"/>
    <arg name="initial_waypoint" value="wp8_1"/>
    <arg name="initial_yaw" value="3.14159"/>
    <arg name="apply_effects" value="false"/>
    <arg name="check_conditions" value="false"/>
    <arg name="max_linear_speed" value="$(arg max_linear_speed)"/>
    <arg name="block_timeout" value="60.0"/>
    <arg name="path_timeout" value="$(arg path_timeout)"/>
  </include>
  <include if="$(eval robots == 'all' or 'robot3' in robots.split())"
           file="$(find rosplan_multirobot)/launch/robot.launch">
    <arg name="robot_host" value="$(arg robot_host)"/>
    <arg name="robot_name" value="robot3"/>
    <arg name="use_sim_time" value="$(eval '' if server else 'true')"/>
    <arg name="world" value="$(arg world)"/>
    <arg name="initial_waypoint" value="wp1_5"/>
    <arg name="initial_yaw" value="0"/>
    <arg name="apply_effects" value="false"/>
    <arg name="check_conditions" value="false"/>
    <arg name="max_linear_speed" value="$(arg max_linear_speed)"/>
    <arg name="block_timeout" value="60.0"/>
    <arg name="path_timeout" value="$(arg path_timeout)"/>
  </include>
  <include if="$(eval robots == 'all' or 'robot4' in robots.split())"
           file="$(find rosplan_multirobot)/launch/robot.launch">
    <arg name="robot_host" value="$(arg robot_host)"/>
    <arg name="robot_name" value="robot4"/>
    <arg name="use_sim_time" value="$(eval '' if server else 'true')"/>
    <arg name="world" value="$(arg world)"/>
    <arg name="initial_waypoint" value="wp5_7"/>
    <arg name="initial_yaw" value="3.14159"/>
    <arg name="apply_effects" value="false"/>
    <arg name="check_conditions" value="false"/>
    <arg name="max_linear_speed" value="$(arg max_linear_speed)"/>
    <arg name="block_timeout" value="60.0"/>
    <arg name="path_timeout" value="$(arg path_timeout)"/>
  </include>
  <include if="$(eval robots == 'all' or 'robot5' in robots.split())"
           file="$(find rosplan_multirobot)/launch/robot.launch">
    <arg name="robot_host" value="$(arg robot_host)"/>
    <arg name="robot_name" value="robot5"/>
    <arg name="use_sim_time" value="$(eval '' if server else 'true')"/>
    <arg name="world" value="$(arg world)"/>
    <arg name="initial_waypoint" value="wp9_2"/>
    <arg name="initial_yaw" value="3.14159"/>
    <arg name="apply_effects" value="false"/>
    <arg name="check_conditions" value="false"/>
    <arg name="max_linear_speed" value="$(arg max_linear_speed)"/>
    <arg name="block_timeout" value="60.0"/>
    <arg name="path_timeout" value="$(arg path_timeout)"/>
  </include>
  <include if="$(eval robot_host == 'fleet' and robots != 'none')"
           file="$(find rosplan_multirobot)/launch/fleet_host.launch">
    <arg name="robots" value="$(eval 'robot1 robot2 robot3 robot4 robot5' if robots == 'all' else robots)"/>
  </include>
  <node if="$(eval autostart and server)" pkg="rosplan_multirobot" type="sim3_requests" name="sim3_requests"
        output="screen" required="$(arg exit_when_done)">
    <param name="world" value="$(arg world)"/>
    <param name="requests" value="$(arg requests)"/>
    <param name="start_delay" value="$(eval 2.0 if record else 0.0)"/>
    <param name="exit_when_done" value="$(arg exit_when_done)"/>
    <param name="wait_for" value="/nav_multirobot/plan_path /rosplan_knowledge_base/domain/operator_details /robot1/goto_waypoint_interface/get_loggers /robot2/goto_waypoint_interface/get_loggers /robot3/goto_waypoint_interface/get_loggers /robot4/goto_waypoint_interface/get_loggers /robot5/goto_waypoint_interface/get_loggers"/>
  </node>
  <include if="$(arg rviz)" file="$(find rosplan_multirobot)/launch/rviz.launch">
    <arg name="world" value="$(arg world)"/>
  </include>
</launch>

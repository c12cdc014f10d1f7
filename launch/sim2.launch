<launch>
  <!-- Simulation 2: 8 robots cross the four-corridor map, one goto_waypoint each at t=0.
       speed_perturbation p gives the robots maximum speeds of max_linear_speed * (1 + p * k),
       k in [-1, 1] fixed per robot (p = 0.3: +-30 %). -->
  <!-- server: this host runs the server side (launch/server.launch, the mission runner);
       robots: the robot groups it runs, all, none or a list ("robot1 robot2").
       Defaults: one host runs everything; docs/deployment.md splits a run across hosts. -->
  <arg name="server" default="true"/>
  <arg name="robots" default="all"/>
  <!-- robot_host: per_robot, one group of nodes per robot; fleet, one fleet_host process runs
       the nodes of every robot this host runs (launch/fleet_host.launch) -->
  <arg name="robot_host" default="per_robot"/>
  <arg name="dispatch_mode" default="multirobot"/>
  <!-- nav_multirobot's ~backend: grid (cells) or roadmap (OMPL roadmap, timed poses; the
       robots' goto_waypoint then follows timed poses, see its ~path_mode) -->
  <arg name="nav_backend" default="grid"/>
  <arg name="real_time_factor" default="1.0"/>
  <arg name="duration_noise" default="0.0"/>
  <arg name="record" default="false"/>
  <!-- RViz with rviz/fleet.rviz (launch/rviz.launch) -->
  <arg name="rviz" default="false"/>
  <arg name="bag" default="$(env ROS_HOME)/sim2.bag"/>
  <arg name="autostart" default="true"/>
  <arg name="result_file" default=""/>
  <arg name="planner" default="portfolio"/>
  <arg name="max_linear_speed" default="0.5"/>
  <arg name="speed_perturbation" default="0.0"/>
  <arg name="gui" default="false"/>
  <arg name="action_timeout_factor" default="$(eval 14.0 if arg('nav_backend') == 'roadmap' else 10.0)"/>
  <arg name="world" default="$(find rosplan_multirobot)/worlds/corridors.yaml"/>
  <arg name="domain" default="$(find rosplan_multirobot)/domains/doors/domain.pddl"/>
  <arg name="problem" default="$(find rosplan_multirobot)/domains/doors/sim2.pddl"/>
  <arg name="generated_problem_path" default="$(env ROS_HOME)/sim2_$(anon p)_problem.pddl"/>
  <arg name="data_path" default="$(env ROS_HOME)/sim2_$(anon p)_data"/>
  <!-- the roadmap's eight requests are planned together (seconds of wall time, during which
       simulated time runs on) and its robots stop at every roadmap vertex: more time, here and
       in action_timeout_factor -->
  <arg name="path_timeout" default="$(eval 120.0 if arg('nav_backend') == 'roadmap' else 80.0)"/>

  <include if="$(arg server)" file="$(find rosplan_multirobot)/launch/server.launch">
    <arg name="world" value="$(arg world)"/>
    <arg name="domain" value="$(arg domain)"/>
    <arg name="problem" value="$(arg problem)"/>
    <arg name="sim_robots" value="[{name: robot1, waypoint: wp1_1, heading: east}, {name: robot2, waypoint: wp1_3, heading: east}, {name: robot3, waypoint: wp1_4, heading: east}, {name: robot4, waypoint: wp1_7, heading: east}, {name: robot5, waypoint: wp9_1, heading: west}, {name: robot6, waypoint: wp9_3, heading: west}, {name: robot7, waypoint: wp9_5, heading: west}, {name: robot8, waypoint: wp9_7, heading: west}]"/>
    <arg name="real_time_factor" value="$(arg real_time_factor)"/>
    <arg name="gui" value="$(arg gui)"/>
    <arg name="publish_rate" value="20"/>
    <arg name="nav_backend" value="$(arg nav_backend)"/>
    <arg name="robot_starts" value="{robot1: wp1_1, robot2: wp1_3, robot3: wp1_4, robot4: wp1_7, robot5: wp9_1, robot6: wp9_3, robot7: wp9_5, robot8: wp9_7}"/>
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
    <arg name="initial_waypoint" value="wp1_1"/>
    <arg name="initial_yaw" value="0"/>
    <arg name="max_linear_speed" value="$(eval max_linear_speed * (1.0 + speed_perturbation * 1))"/>
    <arg name="block_timeout" value="60.0"/>
    <arg name="path_timeout" value="$(arg path_timeout)"/>
  </include>
  <include if="$(eval robots == 'all' or 'robot2' in robots.split())"
           file="$(find rosplan_multirobot)/launch/robot.launch">
    <arg name="robot_host" value="$(arg robot_host)"/>
    <arg name="robot_name" value="robot2"/>
    <arg name="use_sim_time" value="$(eval '' if server else 'true')"/>
    <arg name="world" value="$(arg world)"/>
    <arg name="initial_waypoint" value="wp1_3"/>
    <arg name="initial_yaw" value="0"/>
    <arg name="max_linear_speed" value="$(eval max_linear_speed * (1.0 + speed_perturbation * -1))"/>
    <arg name="block_timeout" value="60.0"/>
    <arg name="path_timeout" value="$(arg path_timeout)"/>
  </include>
  <include if="$(eval robots == 'all' or 'robot3' in robots.split())"
           file="$(find rosplan_multirobot)/launch/robot.launch">
    <arg name="robot_host" value="$(arg robot_host)"/>
    <arg name="robot_name" value="robot3"/>
    <arg name="use_sim_time" value="$(eval '' if server else 'true')"/>
    <arg name="world" value="$(arg world)"/>
    <arg name="initial_waypoint" value="wp1_4"/>
    <arg name="initial_yaw" value="0"/>
    <arg name="max_linear_speed" value="$(eval max_linear_speed * (1.0 + speed_perturbation * 0.5))"/>
    <arg name="block_timeout" value="60.0"/>
    <arg name="path_timeout" value="$(arg path_timeout)"/>
  </include>
  <include if="$(eval robots == 'all' or 'robot4' in robots.split())"
           file="$(find rosplan_multirobot)/launch/robot.launch">
    <arg name="robot_host" value="$(arg robot_host)"/>
    <arg name="robot_name" value="robot4"/>
    <arg name="use_sim_time" value="$(eval '' if server else 'true')"/>
    <arg name="world" value="$(arg world)"/>
    <arg name="initial_waypoint" value="wp1_7"/>
    <arg name="initial_yaw" value="0"/>
    <arg name="max_linear_speed" value="$(eval max_linear_speed * (1.0 + speed_perturbation * -0.5))"/>
    <arg name="block_timeout" value="60.0"/>
    <arg name="path_timeout" value="$(arg path_timeout)"/>
  </include>
  <include if="$(eval robots == 'all' or 'robot5' in robots.split())"
           file="$(find rosplan_multirobot)/launch/robot.launch">
    <arg name="robot_host" value="$(arg robot_host)"/>
    <arg name="robot_name" value="robot5"/>
    <arg name="use_sim_time" value="$(eval '' if server else 'true')"/>
    <arg name="world" value="$(arg world)"/>
    <arg name="initial_waypoint" value="wp9_1"/>
    <arg name="initial_yaw" value="3.14159"/>
    <arg name="max_linear_speed" value="$(eval max_linear_speed * (1.0 + speed_perturbation * -1))"/>
    <arg name="block_timeout" value="60.0"/>
    <arg name="path_timeout" value="$(arg path_timeout)"/>
  </include>
  <include if="$(eval robots == 'all' or 'robot6' in robots.split())"
           file="$(find rosplan_multirobot)/launch/robot.launch">
    <arg name="robot_host" value="$(arg robot_host)"/>
    <arg name="robot_name" value="robot6"/>
    <arg name="use_sim_time" value="$(eval '' if server else 'true')"/>
    <arg name="world" value="$(arg world)"/>
    <arg name="initial_waypoint" value="wp9_3"/>
    <arg name="initial_yaw" value="3.14159"/>
    <arg name="max_linear_speed" value="$(eval max_linear_speed * (1.0 + speed_perturbation * 1))"/>
    <arg name="block_timeout" value="60.0"/>
    <arg name="path_timeout" value="$(arg path_timeout)"/>
  </include>
  <include if="$(eval robots == 'all' or 'robot7' in robots.split())"
           file="$(find rosplan_multirobot)/launch/robot.launch">
    <arg name="robot_host" value="$(arg robot_host)"/>
    <arg name="robot_name" value="robot7"/>
    <arg name="use_sim_time" value="$(eval '' if server else 'true')"/>
    <arg name="world" value="$(arg world)"/>
    <arg name="initial_waypoint" value="wp9_5"/>
    <arg name="initial_yaw" value="3.14159"/>
    <arg name="max_linear_speed" value="$(eval max_linear_speed * (1.0 + speed_perturbation * -0.25))"/>
    <arg name="block_timeout" value="60.0"/>
    <arg name="path_timeout" value="$(arg path_timeout)"/>
  </include>
  <include if="$(eval robots == 'all' or 'robot8' in robots.split())"
           file="$(find rosplan_multirobot)/launch/robot.launch">
    <arg name="robot_host" value="$(arg robot_host)"/>
    <arg name="robot_name" value="robot8"/>
    <arg name="use_sim_time" value="$(eval '' if server else 'true')"/>
    <arg name="world" value="$(arg world)"/>
    <arg name="initial_waypoint" value="wp9_7"/>
    <arg name="initial_yaw" value="3.14159"/>
    <arg name="max_linear_speed" value="$(eval max_linear_speed * (1.0 + speed_perturbation * 0.75))"/>
    <arg name="block_timeout" value="60.0"/>
    <arg name="path_timeout" value="$(arg path_timeout)"/>
  </include>
  <include if="$(eval robot_host == 'fleet' and robots != 'none')"
           file="$(find rosplan_multirobot)/launch/fleet_host.launch">
    <arg name="robots" value="$(eval 'robot1 robot2 robot3 robot4 robot5 robot6 robot7 robot8' if robots == 'all' else robots)"/>
  </include>
  <node if="$(eval autostart and server)" pkg="rosplan_multirobot" type="mission_runner" name="mission_runner"
        output="screen" required="true">
    <param name="wait_for" value="/nav_multirobot/plan_path /robot1/goto_waypoint_interface/get_loggers /robot2/goto_waypoint_interface/get_loggers /robot3/goto_waypoint_interface/get_loggers /robot4/goto_waypoint_interface/get_loggers /robot5/goto_waypoint_interface/get_loggers /robot6/goto_waypoint_interface/get_loggers /robot7/goto_waypoint_interface/get_loggers /robot8/goto_waypoint_interface/get_loggers"/>
    <param name="result_file" value="$(arg result_file)"/>
  </node>
  <include if="$(arg rviz)" file="$(find rosplan_multirobot)/launch/rviz.launch">
    <arg name="world" value="$(arg world)"/>
  </include>
</launch>

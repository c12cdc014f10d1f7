<launch>
  <!-- The server host's half of a deployment: knowledge base, problem, planner and parsing
       interfaces, dispatcher, mission loop, nav_multirobot, world server and (optionally) the
       Bullet simulator, which is the clock of every host (/use_sim_time, /clock). Each robot's
       nodes run on its own host: launch/robot.launch with robot_name (docs/deployment.md).
       The scenario launch files include this one (server:=true) and robot.launch per robot. -->
  <arg name="world" default="$(find rosplan_multirobot)/worlds/doors.yaml"/>
  <arg name="domain" default="$(find rosplan_multirobot)/domains/doors/domain.pddl"/>
  <arg name="problem" default="$(find rosplan_multirobot)/domains/doors/sim1.pddl"/>

  <!-- planning, dispatch and the mission loop; false: the knowledge base only (no problem
       interface), for runs driven without the task planner -->
  <arg name="mission" default="true"/>
  <arg name="planner" default="portfolio"/>
  <arg name="dispatch_mode" default="multirobot"/>
  <arg name="apply_effects" default="false"/>
  <arg name="max_replans" default="3"/>
  <arg name="cancel_wait" default="5.0"/>
  <arg name="action_timeout_factor" default="2.0"/>
  <!-- the operator parameter naming an action's robot (the dispatcher latches it for bags) -->
  <arg name="robot_param_key" default="v"/>
  <arg name="generated_problem_path" default="$(env ROS_HOME)/problem_$(anon p).pddl"/>
  <arg name="data_path" default="$(env ROS_HOME)/rosplan_$(anon p)_data"/>

  <!-- nav_multirobot: ~backend grid or roadmap; robot name -> start waypoint -->
  <arg name="nav" default="true"/>
  <arg name="nav_backend" default="grid"/>
  <arg name="robot_starts" default="{}"/>
  <arg name="doors_passable" default="true"/>

  <arg name="world_server" default="true"/>

  <!-- the simulator: sim_robots is bullet_sim's robots list (YAML text); with sim:=false the
       robots are real and every host runs on wall time (synchronise the clocks: chrony) -->
  <arg name="sim" default="true"/>
  <arg name="sim_robots" default="[]"/>
  <arg name="real_time_factor" default="1.0"/>
  <arg name="gui" default="false"/>
  <arg name="publish_rate" default="50"/>

  <arg name="record" default="false"/>
  <arg name="bag" default="$(env ROS_HOME)/run.bag"/>

  <param unless="$(arg sim)" name="/use_sim_time" value="false"/>
  <include if="$(arg sim)" file="$(find rosplan_multirobot)/launch/bullet_sim.launch">
    <arg name="world" value="$(arg world)"/>
    <arg name="robots" value="$(arg sim_robots)"/>
    <arg name="real_time_factor" value="$(arg real_time_factor)"/>
    <arg name="gui" value="$(arg gui)"/>
    <arg name="publish_rate" value="$(arg publish_rate)"/>
  </include>
  <include if="$(arg nav)" file="$(find rosplan_multirobot)/launch/nav_multirobot.launch">
    <arg name="world" value="$(arg world)"/>
    <arg name="backend" value="$(arg nav_backend)"/>
    <arg name="robot_starts" value="$(arg robot_starts)"/>
    <arg name="doors_passable" value="$(arg doors_passable)"/>
  </include>
  <include if="$(arg mission)" file="$(find rosplan_multirobot)/launch/mission.launch">
    <arg name="domain_path" value="$(arg domain)"/>
    <arg name="problem_path" value="$(arg problem)"/>
    <arg name="planner" value="$(arg planner)"/>
    <arg name="dispatch_mode" value="$(arg dispatch_mode)"/>
    <arg name="apply_effects" value="$(arg apply_effects)"/>
    <arg name="max_replans" value="$(arg max_replans)"/>
    <arg name="cancel_wait" value="$(arg cancel_wait)"/>
    <!-- own file: other runs in the same ROS_HOME must not overwrite our problem -->
    <arg name="generated_problem_path" value="$(arg generated_problem_path)"/>
    <arg name="data_path" value="$(arg data_path)"/>
    <arg name="action_timeout_factor" value="$(arg action_timeout_factor)"/>
    <arg name="robot_param_key" value="$(arg robot_param_key)"/>
    <!-- the dispatcher ends a plan at once when nav_multirobot or the simulator dies (the
         simulator's death stops /clock: nothing timed in ROS time would end the plan) -->
    <arg name="required_nodes" value="$(eval ('/nav_multirobot ' if nav else '') + ('/bullet_sim' if sim else ''))"/>
  </include>
  <include unless="$(arg mission)" file="$(find rosplan_multirobot)/launch/knowledge_base.launch">
    <arg name="domain_path" value="$(arg domain)"/>
    <arg name="problem_path" value="$(arg problem)"/>
    <arg name="problem_interface" value="false"/>
  </include>
  <include if="$(arg world_server)" file="$(find rosplan_multirobot)/launch/world_server.launch">
    <arg name="world" value="$(arg world)"/>
  </include>
  <include if="$(arg record)" file="$(find rosplan_multirobot)/launch/record.launch">
    <arg name="bag" value="$(arg bag)"/>
  </include>
</launch>

<launch>
  <!-- One robot's launch group: namespace <robot_name>, tf_prefix, initial pose, one node per
       action. goto_waypoint follows nav_multirobot's paths; open_door/close_door use the
       simulator's /set_door (door_interface_type: door_interface, or door_interface_cpp for the
       roscpp one); simulated_actions: space-separated action names served by one
       simulated_action_interface node (the blocks2 manipulators, the rovers).
       Alone on a robot's own host (docs/deployment.md): ROS_MASTER_URI names the server's
       master, ROS_IP (or ROS_HOSTNAME) this host's address, and
         roslaunch rosplan_multirobot robot.launch robot_name:=robot1 initial_waypoint:=wp1 use_sim_time:=true
       with roslaunch's wait option (it waits for the server's master instead of starting one).
       use_sim_time: true / false sets /use_sim_time before this host's nodes start (a robot
       host started alongside the server must not read it before the server has set it);
       empty (default) leaves it to the server's launch.
       robot_name is the robot's PDDL object (what dispatches address, what nav plans for);
       namespace its ROS namespace and tf_prefix (the simulator's robot name), by default the
       same. simulated_actions:=auto serves the operators of domain whose robot parameter
       (robot_param_key) robot_type satisfies, less those the goto and door nodes serve.
       robot_host: per_robot (default) starts the robot's nodes here; fleet sets the same
       parameters (/<namespace>/<node>/<param>, what each node reads as ~param) and the list
       /<namespace>/hosted_nodes, and starts nothing: one fleet_host node (launch/fleet_host.launch)
       runs the nodes of every robot listed, under the same names. The roscpp door interface
       always runs as its own node.
       A domain of its own (the scenario's vocabulary, pddl/vocabulary.py): drive_action is the
       operator goto_waypoint_interface serves (from_param_key/to_param_key its waypoint
       parameters, location_predicate the fact recovery writes), open_door_action /
       close_door_action those the door interfaces serve (door_param_key their door parameter);
       the node names stay. -->
  <arg name="robot_name"/>
  <arg name="namespace" default="$(arg robot_name)"/>
  <arg name="robot_type" default="robot"/>
  <arg name="domain" default="$(find rosplan_multirobot)/domains/doors/domain.pddl"/>
  <arg name="use_sim_time" default=""/>
  <arg name="world" default="$(find rosplan_multirobot)/worlds/doors.yaml"/>
  <arg name="initial_waypoint" default=""/>
  <arg name="initial_yaw" default="0.0"/>
  <arg name="goto" default="true"/>
  <arg name="doors" default="false"/>
  <arg name="door_interface_type" default="door_interface"/>
  <arg name="simulated_actions" default=""/>
  <arg name="robot_param_key" default="v"/>
  <arg name="drive_action" default="goto_waypoint"/>
  <arg name="location_predicate" default="robot_at"/>
  <arg name="from_param_key" default="from"/>
  <arg name="to_param_key" default="to"/>
  <arg name="open_door_action" default="open_door"/>
  <arg name="close_door_action" default="close_door"/>
  <arg name="door_param_key" default="d"/>
  <arg name="apply_effects" default="true"/>
  <!-- check an action's conditions against the knowledge base before starting it and before
       ending it (false: the knowledge base holds no state, e.g. sim3's path requests) -->
  <arg name="check_conditions" default="true"/>
  <arg name="duration_noise" default="0.0"/>
  <arg name="seed" default="0"/>
  <arg name="block_timeout" default="30.0"/>
  <!-- sim seconds after which a drive fails by itself; 0: from the plan, the planned duration
       x path_timeout_factor + path_timeout_margin -->
  <arg name="path_timeout" default="0.0"/>
  <arg name="path_timeout_factor" default="3.0"/>
  <arg name="path_timeout_margin" default="20.0"/>
  <!-- the dispatcher's action_timeout_factor: goto repairs a failed drive locally within that
       budget (0: no budget, at most max_attempts drives) -->
  <arg name="action_timeout_factor" default="0.0"/>
  <arg name="max_attempts" default="12"/>
  <!-- "robot3:2 robot9:1": the robot named stops half-way on its N-th drive (failures
       injected for tests) -->
  <arg name="fail_drives" default=""/>
  <!-- also tell nav_multirobot about doors (its ~doors_passable false) -->
  <arg name="nav_door_service" default=""/>
  <arg name="max_linear_speed" default="0.5"/>
  <arg name="fail_count" default="0"/>
  <arg name="knowledge_base" default="rosplan_knowledge_base"/>
  <arg name="robot_host" default="per_robot"/>
  <arg name="own_nodes" value="$(eval robot_host == 'per_robot')"/>
  <arg name="hosted_doors" value="$(eval doors and door_interface_type == 'door_interface')"/>
  <param if="$(eval use_sim_time != '')" name="/use_sim_time" value="$(arg use_sim_time)"/>
  <group ns="$(arg namespace)">
    <param name="tf_prefix" value="$(arg namespace)"/>
    <node if="$(eval goto and own_nodes)" pkg="rosplan_multirobot" type="goto_waypoint_interface"
          name="goto_waypoint_interface" output="log"/>
    <group if="$(arg goto)" ns="goto_waypoint_interface">
      <param name="robot_name" value="$(arg robot_name)"/>
      <param name="pddl_action_name" value="$(arg drive_action)"/>
      <param name="robot_param_key" value="$(arg robot_param_key)"/>
      <param name="location_predicate" value="$(arg location_predicate)"/>
      <param name="from_param_key" value="$(arg from_param_key)"/>
      <param name="to_param_key" value="$(arg to_param_key)"/>
      <param name="knowledge_base" value="$(arg knowledge_base)"/>
      <param name="apply_effects" value="$(arg apply_effects)"/>
      <param name="check_conditions" value="$(arg check_conditions)"/>
      <param name="world" value="$(arg world)"/>
      <param name="initial_waypoint" value="$(arg initial_waypoint)"/>
      <param name="initial_yaw" value="$(arg initial_yaw)"/>
      <param name="block_timeout" value="$(arg block_timeout)"/>
      <param name="path_timeout" value="$(arg path_timeout)"/>
      <param name="path_timeout_factor" value="$(arg path_timeout_factor)"/>
      <param name="path_timeout_margin" value="$(arg path_timeout_margin)"/>
      <param name="action_timeout_factor" value="$(arg action_timeout_factor)"/>
      <param name="max_attempts" value="$(arg max_attempts)"/>
      <param name="fail_drives" value="$(arg fail_drives)"/>
      <param name="max_linear_speed" value="$(arg max_linear_speed)"/>
    </group>
    <node if="$(eval doors and (own_nodes or not hosted_doors))" pkg="rosplan_multirobot"
          type="$(arg door_interface_type)" name="open_door_interface" output="log"/>
    <group if="$(arg doors)" ns="open_door_interface">
      <param name="robot_name" value="$(arg robot_name)"/>
      <param name="pddl_action_name" value="$(arg open_door_action)"/>
      <param name="opens" value="true"/>
      <param name="door_param_key" value="$(arg door_param_key)"/>
      <param name="robot_param_key" value="$(arg robot_param_key)"/>
      <param name="knowledge_base" value="$(arg knowledge_base)"/>
      <param name="apply_effects" value="$(arg apply_effects)"/>
      <param name="check_conditions" value="$(arg check_conditions)"/>
      <param name="duration_noise" value="$(arg duration_noise)"/>
      <param name="seed" value="$(arg seed)"/>
      <param name="nav_door_service" value="$(arg nav_door_service)"/>
    </group>
    <node if="$(eval doors and (own_nodes or not hosted_doors))" pkg="rosplan_multirobot"
          type="$(arg door_interface_type)" name="close_door_interface" output="log"/>
    <group if="$(arg doors)" ns="close_door_interface">
      <param name="robot_name" value="$(arg robot_name)"/>
      <param name="pddl_action_name" value="$(arg close_door_action)"/>
      <param name="opens" value="false"/>
      <param name="door_param_key" value="$(arg door_param_key)"/>
      <param name="robot_param_key" value="$(arg robot_param_key)"/>
      <param name="knowledge_base" value="$(arg knowledge_base)"/>
      <param name="apply_effects" value="$(arg apply_effects)"/>
      <param name="check_conditions" value="$(arg check_conditions)"/>
      <param name="duration_noise" value="$(arg duration_noise)"/>
      <param name="seed" value="$(arg seed)"/>
      <param name="nav_door_service" value="$(arg nav_door_service)"/>
    </group>
    <node if="$(eval simulated_actions != '' and own_nodes)" pkg="rosplan_multirobot"
          type="simulated_action_interface" name="simulated_action_interface" output="log"/>
    <group if="$(eval simulated_actions != '')" ns="simulated_action_interface">
      <param name="robot_name" value="$(arg robot_name)"/>
      <param name="actions" value="$(arg simulated_actions)"/>
      <param name="domain_path" value="$(arg domain)"/>
      <param name="robot_type" value="$(arg robot_type)"/>
      <param name="exclude_actions"
             value="$(eval ((drive_action + ' ') if goto else '') + ((open_door_action + ' ' + close_door_action) if doors else ''))"/>
      <param name="robot_param_key" value="$(arg robot_param_key)"/>
      <param name="knowledge_base" value="$(arg knowledge_base)"/>
      <param name="apply_effects" value="$(arg apply_effects)"/>
      <param name="check_conditions" value="$(arg check_conditions)"/>
      <param name="duration_noise" value="$(arg duration_noise)"/>
      <param name="seed" value="$(arg seed)"/>
      <param name="fail_count" value="$(arg fail_count)"/>
    </group>
    <param unless="$(arg own_nodes)" name="hosted_nodes"
           value="$(eval ' '.join((['goto_waypoint_interface:goto_waypoint_interface'] if goto else [])
                  + (['open_door_interface:door_interface', 'close_door_interface:door_interface'] if hosted_doors else [])
                  + (['simulated_action_interface:simulated_action_interface'] if simulated_actions != '' else [])))"/>
  </group>
</launch>

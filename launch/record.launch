<launch>
  <!-- rosbag record of a run: dispatch, feedback, odometry, ground truth, paths, sub-goals,
       contacts, robot distance, door states, mission status and the dispatcher's robot parameter
       key (the analysis attributes actions to robots by it). -->
  <arg name="bag" default="$(env ROS_HOME)/run.bag"/>
  <node pkg="rosbag" type="record" name="recorder" output="log"
        args="-O $(arg bag) -e '/kcl_rosplan/.*|/[A-Za-z][A-Za-z0-9_]*/(odom|ground_truth)|/robot_paths|/sub_goal_achieved|/contacts|/min_robot_distance|/door_states|/rosplan_mission/status|/nav_multirobot/reserved_paths|/rosplan_plan_dispatcher/robot_param_key'"/>
</launch>

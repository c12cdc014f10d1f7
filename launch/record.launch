<launch>
  <!-- rosbag record of a run: dispatch, feedback, odometry, ground truth, paths, sub-goals,
       contacts, robot distance, door states, mission status and the dispatcher's robot parameter
       key (the analysis attributes actions to robots by it).
       lz4-compressed chunks: the 50 Hz odometry and ground truth of every robot are most of a
       bag and shrink about 20 times (scenarios/warehouse16.yaml: 206 MB of messages in a 12.8 MB
       bag for 155 sim s, about 50 MB per 10 sim minutes); the messages are the same, so the
       analysis (rosbags reads lz4) is too. -->
  <arg name="bag" default="$(env ROS_HOME)/run.bag"/>
  <node pkg="rosbag" type="record" name="recorder" output="log"
        args="--lz4 -O $(arg bag) -e '/kcl_rosplan/.*|/[A-Za-z][A-Za-z0-9_]*/(odom|ground_truth)|/robot_paths|/sub_goal_achieved|/contacts|/min_robot_distance|/door_states|/rosplan_mission/status|/nav_multirobot/reserved_paths|/rosplan_plan_dispatcher/robot_param_key'"/>
</launch>

<launch>
  <!-- rosbag record of a run: dispatch, feedback, odometry, ground truth, paths, sub-goals,
       contacts, robot distance, door states and mission status. -->
  <arg name="bag" default="$(env ROS_HOME)/run.bag"/>
  <node pkg="rosbag" type="record" name="recorder" output="log"
        args="-O $(arg bag) -e '/kcl_rosplan/.*|/[a-z]+[0-9]+/(odom|ground_truth)|/robot_paths|/sub_goal_achieved|/contacts|/min_robot_distance|/door_states|/rosplan_mission/status|/nav_multirobot/reserved_paths'"/>
</launch>

<launch>
  <!-- The Bullet simulator (stands in for Gazebo). robots: YAML text, a list of
       {name, x, y, yaw} / {name, waypoint[, heading]} / {name, cell: [x, y][, heading]};
       robots_file: a YAML file with the same list (used when robots is empty). -->
  <arg name="world" default="$(find rosplan_multirobot)/worlds/doors.yaml"/>
  <arg name="robots" default="[{name: robot1, waypoint: wp1}, {name: robot2, waypoint: wp0}]"/>
  <arg name="robots_file" default=""/>
  <arg name="real_time_factor" default="1.0"/>
  <arg name="gui" default="false"/>
  <arg name="physics_step" default="0.01"/>
  <!-- rates in Hz of sim time; odom, tf, ground truth and clock default to publish_rate -->
  <arg name="publish_rate" default="50"/>
  <arg name="odom_rate" default="$(arg publish_rate)"/>
  <arg name="tf_rate" default="$(arg publish_rate)"/>
  <arg name="ground_truth_rate" default="$(arg publish_rate)"/>
  <arg name="clock_rate" default="$(arg publish_rate)"/>
  <!-- sim s without cmd_vel before a robot brakes to a stop (0: a command holds forever) -->
  <arg name="cmd_vel_timeout" default="0.5"/>
  <!-- wall s of time lost to a starved process that is made up (beyond: not made up) -->
  <arg name="max_catch_up" default="0.1"/>
  <arg name="odom_noise" default="0.0"/>
  <arg name="odom_drift" default="0.0"/>
  <arg name="seed" default="0"/>
  <!-- no longer used (kept so that launch files passing it still work) -->
  <arg name="synchronous_publish" default="false"/>
  <param name="/use_sim_time" value="true"/>
  <!-- not required: its death must not take the knowledge base and the dispatcher down with it;
       the dispatcher names it as a dead required node and fails the plan (server.launch) -->
  <node pkg="rosplan_multirobot" type="bullet_sim" name="bullet_sim" output="screen">
    <param name="world" value="$(arg world)"/>
    <param name="robots" value="$(arg robots)" unless="$(eval robots_file != '')"/>
    <rosparam command="load" file="$(arg robots_file)" param="robots" if="$(eval robots_file != '')"/>
    <param name="real_time_factor" value="$(arg real_time_factor)"/>
    <param name="gui" value="$(arg gui)"/>
    <param name="physics_step" value="$(arg physics_step)"/>
    <param name="publish_rate" value="$(arg publish_rate)"/>
    <param name="odom_rate" value="$(arg odom_rate)"/>
    <param name="tf_rate" value="$(arg tf_rate)"/>
    <param name="ground_truth_rate" value="$(arg ground_truth_rate)"/>
    <param name="clock_rate" value="$(arg clock_rate)"/>
    <param name="cmd_vel_timeout" value="$(arg cmd_vel_timeout)"/>
    <param name="max_catch_up" value="$(arg max_catch_up)"/>
    <param name="odom_noise" value="$(arg odom_noise)"/>
    <param name="odom_drift" value="$(arg odom_drift)"/>
    <param name="seed" value="$(arg seed)"/>
  </node>
</launch>

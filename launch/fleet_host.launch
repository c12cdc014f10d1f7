<launch>
  <!-- One fleet_host process serving the per-robot nodes of every robot listed, under the names
       they would have alone (src/rosplan_multirobot/ros/nodes/fleet_host.py). Each robot's parameters
       come from launch/robot.launch with robot_host:=fleet. robots: the robots' namespaces,
       space-separated; empty: every namespace that has a hosted_nodes parameter. For
       simulations: real robots keep one group of nodes per robot. -->
  <arg name="robots" default=""/>
  <node pkg="rosplan_multirobot" type="fleet_host" name="fleet_host" output="log">
    <param name="robots" type="str" value="$(arg robots)"/>
  </node>
</launch>

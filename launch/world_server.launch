<launch>
  <!-- Publishes a world file for RViz and serves waypoint look-ups. -->
  <arg name="world" default="$(find rosplan_multirobot)/worlds/doors.yaml"/>
  <node pkg="rosplan_multirobot" type="world_server" name="world_server" output="screen">
    <param name="world" value="$(arg world)"/>
  </node>
</launch>

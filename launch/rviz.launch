<launch>
  <!-- RViz with rviz/fleet.rviz: the map and waypoints (world_server), robots with their names,
       planned paths and doors (fleet_markers), nav_multirobot's reserved paths, every robot's tf.
       Every scenario launch includes this with rviz:=true. world: the world file fleet_markers
       draws the doors of (none when empty). -->
  <arg name="world" default=""/>
  <arg name="config" default="$(find rosplan_multirobot)/rviz/fleet.rviz"/>
  <arg name="start_rviz" default="true"/>
  <node pkg="rosplan_multirobot" type="fleet_markers" name="fleet_markers" output="log">
    <param name="world" value="$(arg world)"/>
  </node>
  <node if="$(arg start_rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(arg config)" output="log"/>
</launch>

<launch>
  <!-- Central prioritized space-time path planner (service ~plan_path). -->
  <arg name="world" default="$(find rosplan_multirobot)/worlds/corridors.yaml"/>
  <arg name="motion_model" default="heading"/>
  <arg name="step_duration" default="2.0"/>
  <arg name="doors_passable" default="true"/>
  <!-- grid (cells) or roadmap (OMPL roadmap, timed poses) -->
  <arg name="backend" default="grid"/>
  <!-- robot name -> start waypoint or [x, y]: standing there until their first plan -->
  <arg name="robot_starts" default="{}"/>
  <!-- the robots served besides those of robot_starts (a YAML list); others are refused -->
  <arg name="robots" default="[]"/>
  <!-- a simulator's namespace (e.g. /bullet_sim): sim time stands still while nav plans -->
  <arg name="pause_simulator" default=""/>
  <!-- a robot whose goal others hold for good waits in the waypoint's queue (default: refused) -->
  <arg name="queue_at_busy_waypoints" default="false"/>
  <node pkg="rosplan_multirobot" type="nav_multirobot" name="nav_multirobot" output="screen">
    <param name="pause_simulator" value="$(arg pause_simulator)"/>
    <param name="queue_at_busy_waypoints" value="$(arg queue_at_busy_waypoints)"/>
    <param name="world" value="$(arg world)"/>
    <param name="motion_model" value="$(arg motion_model)"/>
    <param name="step_duration" value="$(arg step_duration)"/>
    <param name="doors_passable" value="$(arg doors_passable)"/>
    <param name="backend" value="$(arg backend)"/>
    <rosparam param="robot_starts" subst_value="true">$(arg robot_starts)</rosparam>
    <param name="frame_id" value="map"/>
    <rosparam param="robots" subst_value="true">$(arg robots)</rosparam>
  </node>
</launch>

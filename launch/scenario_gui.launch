<launch>
  <!-- The scenario tool's web page: open http://<host>:<port>/ in any browser. Launch starts the
       generated mission on this node's master, so the live view shows it. host 0.0.0.0 serves
       other machines too (no authentication: only on a trusted network). -->
  <arg name="host" default="127.0.0.1"/>
  <arg name="port" default="8085"/>
  <arg name="out_dir" default="$(env ROS_HOME)/scenarios"/>
  <node pkg="rosplan_multirobot" type="scenario_gui" name="scenario_gui" output="screen">
    <param name="host" value="$(arg host)"/>
    <param name="port" value="$(arg port)"/>
    <param name="out_dir" value="$(arg out_dir)"/>
  </node>
</launch>

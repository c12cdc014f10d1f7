<launch>
  <!-- The scenario tool's web page: open http://<host>:<port>/ in any browser. Launch starts the
       generated mission on this node's master, so the live view shows it.
       allow: more directories (separated by ':') whose worlds and scenarios the page may open;
       the package and out_dir (with its uploads/) always are. host 0.0.0.0 serves other machines
       too: name the host they use in allowed_hosts (requests naming any other host are refused);
       there is no login, only on a trusted network (docs/scenario_tool.md). -->
  <arg name="host" default="127.0.0.1"/>
  <arg name="port" default="8085"/>
  <arg name="out_dir" default="$(env ROS_HOME)/scenarios"/>
  <arg name="allow" default=""/>
  <arg name="allowed_hosts" default=""/>
  <node pkg="rosplan_multirobot" type="scenario_gui" name="scenario_gui" output="screen">
    <param name="host" value="$(arg host)"/>
    <param name="port" value="$(arg port)"/>
    <param name="out_dir" value="$(arg out_dir)"/>
    <param name="allowed_roots" value="$(arg allow)"/>
    <param name="allowed_hosts" value="$(arg allowed_hosts)"/>
  </node>
</launch>

<launch>
  <!-- The plan dispatcher. dispatch_mode: multirobot (default), graph, concurrent_timed,
       sequential_timed, sequential_on_completion, concurrent_on_completion. -->
  <arg name="domain_path" default="$(find rosplan_multirobot)/domains/doors/domain.pddl"/>
  <arg name="dispatch_mode" default="multirobot"/>
  <arg name="apply_effects" default="false"/>
  <arg name="late_tolerance" default="1.0"/>
  <arg name="action_timeout_factor" default="2.0"/>
  <!-- the operator parameter that names an action's robot (latched on ~robot_param_key) -->
  <arg name="robot_param_key" default="v"/>
  <!-- nodes whose death ends a plan at once (space-separated, e.g. /nav_multirobot) -->
  <arg name="required_nodes" default=""/>
  <node pkg="rosplan_multirobot" type="rosplan_plan_dispatcher" name="rosplan_plan_dispatcher" output="screen">
    <param name="domain_path" value="$(arg domain_path)"/>
    <param name="dispatch_mode" value="$(arg dispatch_mode)"/>
    <param name="apply_effects" value="$(arg apply_effects)"/>
    <param name="late_tolerance" value="$(arg late_tolerance)"/>
    <param name="action_timeout_factor" value="$(arg action_timeout_factor)"/>
    <param name="knowledge_base" value="rosplan_knowledge_base"/>
    <param name="robot_param_key" value="$(arg robot_param_key)"/>
    <param name="required_nodes" value="$(arg required_nodes)"/>
  </node>
</launch>

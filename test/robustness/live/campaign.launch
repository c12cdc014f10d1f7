<launch>
  <!-- The stack bench/robustness.py runs its live corpus against: the knowledge base on seed
       simulation 1 (every refusal logged), the world server and nav_multirobot on the doors world. -->
  <node pkg="rosplan_multirobot" type="rosplan_knowledge_base" name="rosplan_knowledge_base" output="log">
    <param name="domain_path" value="$(find rosplan_multirobot)/domains/doors/domain.pddl"/>
    <param name="problem_path" value="$(find rosplan_multirobot)/domains/doors/sim1.pddl"/>
    <param name="warning_burst" value="100000"/>
  </node>
  <node pkg="rosplan_multirobot" type="world_server" name="world_server" output="log">
    <param name="world" value="$(find rosplan_multirobot)/worlds/doors.yaml"/>
  </node>
  <include file="$(find rosplan_multirobot)/launch/nav_multirobot.launch">
    <arg name="world" value="$(find rosplan_multirobot)/worlds/doors.yaml"/>
  </include>
</launch>

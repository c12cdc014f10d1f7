<launch>
  <!-- ROSPlan's knowledge base, loaded with a domain and (optionally) an initial state. -->
  <arg name="domain_path" default="$(find rosplan_multirobot)/domains/doors/domain.pddl"/>
  <arg name="problem_path" default="$(find rosplan_multirobot)/domains/doors/sim1.pddl"/>
  <arg name="problem_interface" default="true"/>
  <arg name="generated_problem_path" default="$(env ROS_HOME)/problem.pddl"/>
  <node pkg="rosplan_multirobot" type="rosplan_knowledge_base" name="rosplan_knowledge_base" output="screen">
    <param name="domain_path" value="$(arg domain_path)"/>
    <param name="problem_path" value="$(arg problem_path)"/>
  </node>
  <node if="$(arg problem_interface)" pkg="rosplan_multirobot" type="rosplan_problem_interface"
        name="rosplan_problem_interface" output="screen">
    <param name="knowledge_base" value="rosplan_knowledge_base"/>
    <param name="problem_path" value="$(arg generated_problem_path)"/>
  </node>
</launch>

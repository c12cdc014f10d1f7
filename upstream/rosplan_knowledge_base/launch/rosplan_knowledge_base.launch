<?xml version="1.0"?>
<launch>
  <!-- ROSPlan master's rosplan_knowledge_base.launch: same arguments, the knowledgeBase node type
       (this project's knowledge base). The default domain is this repository's doors domain
       (master's points into rosplan_planning_system/test/pddl, which is not shipped here). -->
  <arg name="domain_path" default="$(find rosplan_multirobot)/domains/doors/domain.pddl"/>
  <!-- conditional planning flag: only false is supported -->
  <arg name="use_unknowns" default="false"/>
  <!-- accepted for master's launch files; the knowledge base answers each call as it comes -->
  <arg name="kb_rate" default="100"/>

  <node name="rosplan_knowledge_base" pkg="rosplan_knowledge_base" type="knowledgeBase" respawn="false" output="screen">
    <param name="domain_path" value="$(arg domain_path)"/>
    <param name="use_unknowns" value="$(arg use_unknowns)"/>
    <param name="kb_rate" value="$(arg kb_rate)"/>
  </node>
</launch>

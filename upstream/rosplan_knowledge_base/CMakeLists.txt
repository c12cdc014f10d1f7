cmake_minimum_required(VERSION 3.10)
project(rosplan_knowledge_base)

find_package(catkin REQUIRED)
catkin_package()

# ROSPlan's node type names, each a wrapper that execs rosplan_multirobot's node
# (rosplan_multirobot.ros.adapters.upstream_nodes); installed as catkin relays so rosrun and roslaunch find them
file(GLOB NODE_SCRIPTS ${CMAKE_CURRENT_SOURCE_DIR}/scripts/*)
catkin_install_python(PROGRAMS ${NODE_SCRIPTS} DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

install(DIRECTORY launch DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

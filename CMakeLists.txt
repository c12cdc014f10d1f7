cmake_minimum_required(VERSION 3.10)
project(rosplan_multirobot)

find_package(catkin REQUIRED COMPONENTS
  message_generation
  std_msgs
  std_srvs
  geometry_msgs
  nav_msgs
  sensor_msgs
  diagnostic_msgs
  visualization_msgs
  actionlib_msgs
  roscpp
  rosplan_dispatch_msgs
  rosplan_knowledge_msgs
)

catkin_python_setup()

# this project's own types, every .msg/.srv in the folders: adding a type needs no CMake edit.
# ROSPlan's types live in upstream/rosplan_dispatch_msgs and upstream/rosplan_knowledge_msgs
# (packages of their own, so they travel under ROSPlan's names; tools/build.sh links them into
# the workspace's source space beside this package)
add_message_files(DIRECTORY msg)
add_service_files(DIRECTORY srv)
add_action_files(DIRECTORY action)
generate_messages(DEPENDENCIES std_msgs geometry_msgs nav_msgs diagnostic_msgs visualization_msgs
  actionlib_msgs)

catkin_package(CATKIN_DEPENDS message_runtime std_msgs std_srvs geometry_msgs nav_msgs
  sensor_msgs diagnostic_msgs visualization_msgs actionlib_msgs roscpp rosplan_dispatch_msgs
  rosplan_knowledge_msgs)

include_directories(${catkin_INCLUDE_DIRS})

# C++ nodes (roscpp against the generated headers), one source file each in src_cpp/
file(GLOB CPP_NODES RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}/src_cpp ${CMAKE_CURRENT_SOURCE_DIR}/src_cpp/*.cpp)
foreach(src ${CPP_NODES})
  get_filename_component(node ${src} NAME_WE)
  add_executable(${node} src_cpp/${src})
  add_dependencies(${node} ${PROJECT_NAME}_generate_messages_cpp ${catkin_EXPORTED_TARGETS})
  target_link_libraries(${node} ${catkin_LIBRARIES} ${CMAKE_DL_LIBS})
  install(TARGETS ${node} RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
endforeach()

# LD_PRELOAD shim that keeps roscpp programs of other packages (rosout) on the loopback
# when the host is local (src_c/loopback_bind.c; tools/build.sh starts rosout with it)
add_library(loopback_bind SHARED src_c/loopback_bind.c)
target_link_libraries(loopback_bind ${CMAKE_DL_LIBS})

file(GLOB NODE_SCRIPTS ${CMAKE_CURRENT_SOURCE_DIR}/scripts/*)
catkin_install_python(PROGRAMS ${NODE_SCRIPTS} DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

install(DIRECTORY launch domains worlds DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  file(GLOB ROSTESTS ${CMAKE_CURRENT_SOURCE_DIR}/test/rostest/*.test)
  foreach(t ${ROSTESTS})
    add_rostest(${t})
  endforeach()
endif()

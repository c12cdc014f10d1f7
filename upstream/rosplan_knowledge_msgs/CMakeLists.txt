cmake_minimum_required(VERSION 3.10)
project(rosplan_knowledge_msgs)

find_package(catkin REQUIRED COMPONENTS message_generation std_msgs diagnostic_msgs)

# every .msg/.srv in the folders; the set is ROSPlan master's without the RDDL services
# (test/unit/test_message_md5.py)
add_message_files(DIRECTORY msg)
add_service_files(DIRECTORY srv)
generate_messages(DEPENDENCIES std_msgs diagnostic_msgs)

catkin_package(CATKIN_DEPENDS message_runtime std_msgs diagnostic_msgs)

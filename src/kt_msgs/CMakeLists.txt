cmake_minimum_required(VERSION 3.16)
project(kt_msgs)

find_package(catkin REQUIRED COMPONENTS message_generation std_msgs geometry_msgs actionlib_msgs)

add_message_files(FILES TendonForces.msg LimbState.msg IkResult.msg)
add_service_files(FILES SolveTip.srv)
add_action_files(FILES ReachTip.action)
generate_messages(DEPENDENCIES std_msgs geometry_msgs actionlib_msgs)

catkin_package(CATKIN_DEPENDS message_runtime std_msgs geometry_msgs actionlib_msgs)

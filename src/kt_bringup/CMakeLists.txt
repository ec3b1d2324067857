cmake_minimum_required(VERSION 3.16)
project(kt_bringup)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release)
endif()
add_compile_options(-Wall -Wextra)

find_package(catkin REQUIRED COMPONENTS roscpp kt_msgs visualization_msgs std_srvs kt_inverse geometry_msgs rosbag
             sensor_msgs diagnostic_msgs tf2_ros tf2_eigen message_filters)

catkin_package(CATKIN_DEPENDS roscpp kt_msgs visualization_msgs std_srvs)

# The scripted tendon sequence (CSV in), the tip record (CSV and table out): ROS-free, unit-tested.
add_library(kt_tendon_sequence STATIC src/tendon_sequence.cpp)
target_include_directories(kt_tendon_sequence PUBLIC src)
target_link_libraries(kt_tendon_sequence PUBLIC kt_output_file)  # kt_cosserat_sim's file-writing rules

# A node ending the roslaunch that started it as Ctrl-C does (tendon_sequence_player, tracking_report_node).
add_library(kt_end_parent_launch STATIC src/end_parent_launch.cpp)
target_include_directories(kt_end_parent_launch PUBLIC src ${catkin_INCLUDE_DIRS})
target_link_libraries(kt_end_parent_launch PUBLIC ${catkin_LIBRARIES})

add_executable(tendon_sequence_player src/tendon_sequence_player.cpp)
target_include_directories(tendon_sequence_player PRIVATE ${catkin_INCLUDE_DIRS})
target_link_libraries(tendon_sequence_player kt_tendon_sequence kt_end_parent_launch ${catkin_LIBRARIES})
add_dependencies(tendon_sequence_player ${catkin_EXPORTED_TARGETS})

install(TARGETS tendon_sequence_player RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY config launch DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  find_package(roslaunch REQUIRED)

  catkin_add_gtest(test_tendon_sequence test/test_tendon_sequence.cpp)
  if(TARGET test_tendon_sequence)
    target_link_libraries(test_tendon_sequence kt_tendon_sequence GTest::gtest_main)
    target_compile_definitions(test_tendon_sequence PRIVATE
      KT_DEMO_SEQUENCE="${CMAKE_CURRENT_SOURCE_DIR}/config/demo_sequence.csv")
  endif()

  # The launch files parse and name existing packages, nodes and files.
  roslaunch_add_file_check(launch)


  # tendon_demo.launch end to end (simulator + player): the CSV it writes matches /kt/limb_state.
  add_executable(test_demo_output EXCLUDE_FROM_ALL test/test_demo_output.cpp)
  target_include_directories(test_demo_output PRIVATE ${catkin_INCLUDE_DIRS})
  target_link_libraries(test_demo_output kt_tendon_sequence ${catkin_LIBRARIES} GTest::gtest)
  add_dependencies(test_demo_output ${catkin_EXPORTED_TARGETS})
  if(TARGET tests)
    add_dependencies(tests test_demo_output)
  endif()
  # limb_sim_node (kt_cosserat_sim) comes from the normal build of the workspace.
  add_rostest(test/demo.test DEPENDENCIES tendon_sequence_player test_demo_output)
endif()

# ---- off-screen marker rendering ----
# The limb's markers drawn to PNG without an X server, with OSMesa (Mesa's software rasteriser): a ROS-free core
# (scene, renderer, shape meshes), the MarkerArray adapter (message headers only), marker_snapshot_node, and tests
# that look at real pictures. config/limb.rviz and launch/rviz.launch are the interactive counterpart.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED osmesa)  # libosmesa6-dev; libOSMesa carries the GL entry points: no -lGL
add_library(kt_marker_render STATIC src/render/offscreen_renderer.cpp src/render/shape_meshes.cpp)
target_include_directories(kt_marker_render PUBLIC src/render ${OSMESA_INCLUDE_DIRS})
target_link_libraries(kt_marker_render PUBLIC kt_inverse_plot ${OSMESA_LIBRARIES})

add_library(kt_marker_conversion STATIC src/render/marker_conversion.cpp)
target_include_directories(kt_marker_conversion PUBLIC src/render ${catkin_INCLUDE_DIRS})
target_link_libraries(kt_marker_conversion PUBLIC kt_marker_render)
add_dependencies(kt_marker_conversion ${catkin_EXPORTED_TARGETS})

add_executable(marker_snapshot_node src/render/marker_snapshot_node.cpp)
target_link_libraries(marker_snapshot_node kt_marker_conversion ${catkin_LIBRARIES})
install(TARGETS marker_snapshot_node RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)

  # Pictures of a straight and a bent solved rod (kt_cosserat_model) and of the camera's effect.
  catkin_add_gtest(test_offscreen_renderer test/render/test_offscreen_renderer.cpp)
  if(TARGET test_offscreen_renderer)
    target_link_libraries(test_offscreen_renderer kt_marker_render kt_cosserat_model GTest::gtest_main)
  endif()
  catkin_add_gtest(test_marker_conversion test/render/test_marker_conversion.cpp)
  if(TARGET test_marker_conversion)
    target_link_libraries(test_marker_conversion kt_marker_conversion GTest::gtest_main)
  endif()

  # limb_sim_node + marker_snapshot_node: the snapshots show the rod, and the bent limb differs from the straight.
  add_executable(test_marker_snapshot EXCLUDE_FROM_ALL test/render/test_marker_snapshot.cpp)
  target_link_libraries(test_marker_snapshot kt_marker_render ${catkin_LIBRARIES} GTest::gtest)
  target_include_directories(test_marker_snapshot PRIVATE ${catkin_INCLUDE_DIRS})
  add_dependencies(test_marker_snapshot ${catkin_EXPORTED_TARGETS})
  if(TARGET tests)
    add_dependencies(tests test_marker_snapshot marker_snapshot_node)
  endif()
  add_rostest(test/render/marker_snapshot.test DEPENDENCIES marker_snapshot_node test_marker_snapshot)

  # rviz loads config/limb.rviz under xvfb-run (skipped, and says why, without xvfb-run or rviz).
  catkin_run_tests_target("pyunit" test_rviz_smoke "pyunit-test_rviz_smoke.xml"
    COMMAND "${PYTHON_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test/render/test_rviz_smoke.py --gtest_output=xml:${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/pyunit-test_rviz_smoke.xml"
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
endif()

# ---- waypoints, record/replay ----
# waypoint_player (goal trajectories on kt/goal over the ROS-free kt_waypoints), the tracking-error report live
# (tracking_report_node) and offline on a bag (kt_bag_report), both over the ROS-free kt_tracking.
add_library(kt_waypoints STATIC src/waypoints/trajectory.cpp)
target_include_directories(kt_waypoints PUBLIC src)
target_link_libraries(kt_waypoints PUBLIC kt_cosserat_model)
add_library(kt_tracking STATIC src/bag_report/tracking.cpp)
target_include_directories(kt_tracking PUBLIC src)
target_link_libraries(kt_tracking PUBLIC kt_output_file)  # kt_cosserat_sim's file-writing rules

# kt_session_bag: kt_bag_report's reader of a session bag, over kt_cosserat_sim's checked bag input.
add_library(kt_session_bag STATIC src/bag_report/session_bag.cpp)
target_link_libraries(kt_session_bag PUBLIC kt_tracking kt_bag_input)

add_executable(waypoint_player src/waypoints/waypoint_player.cpp)
add_executable(tracking_report_node src/bag_report/tracking_report_node.cpp)
add_executable(kt_bag_report src/bag_report/kt_bag_report.cpp)
target_link_libraries(waypoint_player kt_waypoints ${catkin_LIBRARIES})
target_link_libraries(tracking_report_node kt_tracking kt_end_parent_launch ${catkin_LIBRARIES})
target_link_libraries(kt_bag_report kt_session_bag)
foreach(node waypoint_player tracking_report_node kt_bag_report)
  target_include_directories(${node} PRIVATE ${catkin_INCLUDE_DIRS})
  add_dependencies(${node} ${catkin_EXPORTED_TARGETS})
endforeach()
install(TARGETS waypoint_player tracking_report_node kt_bag_report
        RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
# play_to_end: rosbag play that ends its roslaunch at the bag's end as Ctrl-C does (replay.launch exit_at_end:=true).
add_executable(play_to_end src/replay/play_to_end.cpp)
target_link_libraries(play_to_end kt_end_parent_launch kt_ros_node_helpers kt_bag_input ${catkin_LIBRARIES})
install(TARGETS play_to_end RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  # Shapes, the reachable shell, the waypoint file's errors, random points as simulator tips; the pairing.
  catkin_add_gtest(test_waypoints test/waypoints/test_trajectory.cpp test/waypoints/test_tracking.cpp)
  if(TARGET test_waypoints)
    target_link_libraries(test_waypoints kt_waypoints kt_tracking GTest::gtest_main)
  endif()
  # kt_bag_report as a process on bags written by the test (no master): --csv's refusals, a failed write, NaN goals,
  # a topic of the wrong type.
  catkin_add_gtest(test_kt_bag_report test/waypoints/test_kt_bag_report.cpp)
  if(TARGET test_kt_bag_report)
    target_include_directories(test_kt_bag_report PRIVATE ${catkin_INCLUDE_DIRS})
    target_link_libraries(test_kt_bag_report kt_output_file ${catkin_LIBRARIES} GTest::gtest_main)
    target_compile_definitions(test_kt_bag_report PRIVATE KT_BAG_REPORT_BINARY="$<TARGET_FILE:kt_bag_report>")
    add_dependencies(test_kt_bag_report kt_bag_report ${catkin_EXPORTED_TARGETS})
  endif()
  # Record a session (record.launch + waypoint_player), count its goals, kt_bag_report on it and on bad bags,
  # replay its goals twice (replay.launch): the same goals give the same commands.
  add_test(NAME kt_bringup_record_replay
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test/waypoints/record_replay.sh ${CATKIN_DEVEL_PREFIX})
  # A bag rviz can show: record.launch's bag holds tf, tip pose, markers, ik_result and joint_states (the tendons
  # by the URDF's joint names, efforts equal to kt/limb_state's and kt/tendon_command's tensions); replay.launch
  # exit_at_end:=true ends by itself after the goals' replay, and watch:=true delivers tf and the markers.
  add_test(NAME kt_bringup_watchable_bag
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test/waypoints/watchable_bag.sh ${CATKIN_DEVEL_PREFIX})
  # README command (1)'s demo (tools/run_demo.sh, demo.launch): it ends by itself, the report and the picture.
  add_test(NAME kt_bringup_demo_end_to_end
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test/waypoints/demo_end_to_end.sh ${CATKIN_DEVEL_PREFIX}
                   ${CMAKE_CURRENT_SOURCE_DIR}/../..)
  # demo_friction.launch (the circle on a limb with tendon friction) end to end: it ends by itself; the report (every
  # goal, the summary, the share within 0.5 mm, maneuvers) and the picture (limb, tip trail, goals) are checked.
  add_executable(test_friction_demo_output EXCLUDE_FROM_ALL test/waypoints/test_friction_demo_output.cpp)
  target_link_libraries(test_friction_demo_output kt_marker_render GTest::gtest)
  add_test(NAME kt_bringup_friction_demo
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test/waypoints/friction_demo.sh ${CATKIN_DEVEL_PREFIX}
                   $<TARGET_FILE:test_friction_demo_output>)
  if(TARGET tests)
    add_dependencies(tests waypoint_player tracking_report_node kt_bag_report test_friction_demo_output)
  endif()
  # Goals at 10 Hz from waypoint_player through bringup.launch: one tendon command per goal (hztest).
  add_rostest(test/command_rate.test DEPENDENCIES waypoint_player)
  # bringup_nodelet.launch: both nodes in one nodelet manager, nodelets with refused parameters not started (the
  # manager runs on), a goal reached.
  add_executable(test_bringup_nodelet EXCLUDE_FROM_ALL test/nodelet/test_bringup_nodelet.cpp)
  target_include_directories(test_bringup_nodelet PRIVATE ${catkin_INCLUDE_DIRS})
  target_link_libraries(test_bringup_nodelet kt_rostest_support)
  add_dependencies(test_bringup_nodelet ${catkin_EXPORTED_TARGETS})
  if(TARGET tests)
    add_dependencies(tests test_bringup_nodelet)
  endif()
  add_rostest(test/nodelet/bringup_nodelet.test DEPENDENCIES test_bringup_nodelet kt_inverse_nodelets kt_limb_sim_nodelet)
  # bringup_nodelet.launch against bringup.launch and limb_sim.launch: the same arguments and parameters (offline).
  catkin_run_tests_target("pyunit" test_nodelet_launch "pyunit-test_nodelet_launch.xml"
    COMMAND "${PYTHON_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test/nodelet/test_nodelet_launch.py --gtest_output=xml:${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/pyunit-test_nodelet_launch.xml"
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
endif()

# ---- sensor inputs of a real limb ----
# limb_state_assembler: a mocap tip (PoseStamped) and load-cell tensions (JointState or TendonForces) to
# kt/limb_state; a thin node over the ROS-free kt_limb_state_assembler (checks, staleness, health) and the
# message_filters pairing (tip_tension_pairing.hpp). docs/real_limb.md, launch/real_limb.launch.
add_library(kt_limb_state_assembler STATIC src/sensors/limb_state_assembler.cpp)
target_include_directories(kt_limb_state_assembler PUBLIC src/sensors)
target_link_libraries(kt_limb_state_assembler PUBLIC kt_cosserat_model)  # its Eigen include directory
add_executable(limb_state_assembler src/sensors/limb_state_assembler_node.cpp src/sensors/assembler_parameters.cpp)
target_include_directories(limb_state_assembler PRIVATE ${catkin_INCLUDE_DIRS})
target_link_libraries(limb_state_assembler kt_limb_state_assembler kt_ros_node_helpers ${catkin_LIBRARIES})
add_dependencies(limb_state_assembler ${catkin_EXPORTED_TARGETS})
install(TARGETS limb_state_assembler RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  # No master: the checks (names, bad input, stamps), the tip offset, pairing limits and staleness, the health;
  # the approximate-time pairing over message_filters.
  catkin_add_gtest(test_limb_state_assembler test/sensors/test_limb_state_assembler.cpp
                   test/sensors/test_tip_tension_pairing.cpp)
  if(TARGET test_limb_state_assembler)
    target_include_directories(test_limb_state_assembler PRIVATE ${catkin_INCLUDE_DIRS})
    target_link_libraries(test_limb_state_assembler kt_limb_state_assembler ${catkin_LIBRARIES} GTest::gtest_main)
    add_dependencies(test_limb_state_assembler ${catkin_EXPORTED_TARGETS})
  endif()
endif()

if(CATKIN_ENABLE_TESTING)
  # The real-limb path under rostest (launch/real_limb.launch): a simulated limb with E x1.2 behind a mocap-like tip
  # (1 mm noise, 20 ms delay) and JointState tensions, the assembler, kt_inverse_node: goals within 2 mm of the true
  # tip.
  add_executable(test_real_limb EXCLUDE_FROM_ALL test/real_limb/test_real_limb.cpp)
  target_include_directories(test_real_limb PRIVATE ${catkin_INCLUDE_DIRS})
  target_link_libraries(test_real_limb kt_limb_file kt_rostest_support)
  add_dependencies(test_real_limb ${catkin_EXPORTED_TARGETS})
  if(TARGET tests)
    add_dependencies(tests test_real_limb limb_state_assembler)
  endif()
  add_rostest(test/real_limb/real_limb.test DEPENDENCIES limb_state_assembler test_real_limb)
  # The same with the marker off the tip (tip_offset) and the mocap pose in limb_base.
  add_rostest(test/real_limb/real_limb_offset.test DEPENDENCIES limb_state_assembler test_real_limb)
  # A hysteretic limb (tendon friction 0.2, E x1.2) on the same path: goals of other histories within 1 mm.
  add_rostest(test/real_limb/real_limb_friction.test DEPENDENCIES limb_state_assembler test_real_limb)
  # The assembler alone: TendonForces tensions, tips through tf2 with an offset, no tips -> no state and a WARN.
  add_executable(test_assembler_node EXCLUDE_FROM_ALL test/sensors/test_assembler_node.cpp)
  target_include_directories(test_assembler_node PRIVATE ${catkin_INCLUDE_DIRS})
  target_link_libraries(test_assembler_node kt_rostest_support)
  add_dependencies(test_assembler_node ${catkin_EXPORTED_TARGETS})
  if(TARGET tests)
    add_dependencies(tests test_assembler_node)
  endif()
  add_rostest(test/sensors/limb_state_assembler.test DEPENDENCIES limb_state_assembler test_assembler_node)
endif()

# ---- several limbs, goals from rviz ----
# clicked_goal_relay: rviz's Publish Point tool (clicked_point) to kt/goal (launch/rviz.launch clicked_goals:=true).
# kt_cosserat_sim's scripts/limb_urdf.py names a limb's URDF links limb_name/... and moves its mount
# (limb_sim.launch limb_name:=, base_xyz:=); launch/two_limbs.launch runs two limbs side by side.
add_executable(clicked_goal_relay src/rviz/clicked_goal_relay.cpp)
target_include_directories(clicked_goal_relay PRIVATE ${catkin_INCLUDE_DIRS})
target_link_libraries(clicked_goal_relay ${catkin_LIBRARIES})
add_dependencies(clicked_goal_relay ${catkin_EXPORTED_TARGETS})
install(TARGETS clicked_goal_relay RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  # two_limbs.launch under rostest: both limbs driven apart (goals, tf, topics, diagnostics), a clicked point a goal.
  add_executable(test_two_limbs EXCLUDE_FROM_ALL test/two_limbs/test_two_limbs.cpp)
  target_include_directories(test_two_limbs PRIVATE ${catkin_INCLUDE_DIRS})
  target_link_libraries(test_two_limbs kt_limb_file kt_rostest_support)
  add_dependencies(test_two_limbs ${catkin_EXPORTED_TARGETS})
  if(TARGET tests)
    add_dependencies(tests test_two_limbs clicked_goal_relay)
  endif()
  add_rostest(test/two_limbs/two_limbs.test DEPENDENCIES clicked_goal_relay test_two_limbs)
endif()

cmake_minimum_required(VERSION 3.16)
project(kt_bringup)

# kt_inverse is a run dependency only (its node and nodelets in the launch files): no library of it is linked here.
find_package(catkin REQUIRED COMPONENTS kt_common kt_cosserat_sim roscpp kt_msgs visualization_msgs std_srvs
             geometry_msgs rosbag sensor_msgs diagnostic_msgs tf2_ros tf2_eigen message_filters)
kt_package_defaults()  # kt_common's CMake helpers
# What this package links of the packages below it, all exported by their catkin_package().
kt_import_package_libraries(kt_common kt_common)
kt_import_package_libraries(kt_cosserat_sim kt_cosserat_model kt_limb_file kt_bag_input)

catkin_package(CATKIN_DEPENDS roscpp kt_msgs visualization_msgs std_srvs)

# The scripted tendon sequence (CSV in), the tip record (CSV and table out): ROS-free, unit-tested.
add_library(kt_tendon_sequence STATIC src/tendon_sequence.cpp)
target_include_directories(kt_tendon_sequence PUBLIC src)
target_link_libraries(kt_tendon_sequence PUBLIC kt_common::kt_common)  # the tools' file-writing rules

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

  kt_add_gtest(test_tendon_sequence test/test_tendon_sequence.cpp LIBRARIES kt_tendon_sequence
               DEFINITIONS KT_DEMO_SEQUENCE="${CMAKE_CURRENT_SOURCE_DIR}/config/demo_sequence.csv")

  # The launch files parse and name existing packages, nodes and files.
  roslaunch_add_file_check(launch)


  # tendon_demo.launch end to end (simulator + player): the CSV it writes matches /kt/limb_state.
  kt_add_rostest_node(test_demo_output test/test_demo_output.cpp LIBRARIES kt_tendon_sequence)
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
find_package(Eigen3 REQUIRED)  # the camera maths
# kt_common: the image and its PNG file.
target_link_libraries(kt_marker_render PUBLIC kt_common::kt_common Eigen3::Eigen ${OSMESA_LIBRARIES})

add_library(kt_marker_conversion STATIC src/render/marker_conversion.cpp)
target_include_directories(kt_marker_conversion PUBLIC src/render ${catkin_INCLUDE_DIRS})
target_link_libraries(kt_marker_conversion PUBLIC kt_marker_render)
add_dependencies(kt_marker_conversion ${catkin_EXPORTED_TARGETS})

add_executable(marker_snapshot_node src/render/marker_snapshot_node.cpp)
target_link_libraries(marker_snapshot_node kt_marker_conversion ${catkin_LIBRARIES})
install(TARGETS marker_snapshot_node RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)

  # Pictures of a straight and a bent solved rod (kt_cosserat_sim::kt_cosserat_model) and of the camera's effect.
  kt_add_gtest(test_offscreen_renderer test/render/test_offscreen_renderer.cpp LIBRARIES kt_marker_render
               kt_cosserat_sim::kt_cosserat_model)
  kt_add_gtest(test_marker_conversion test/render/test_marker_conversion.cpp LIBRARIES kt_marker_conversion)

  # limb_sim_node + marker_snapshot_node: the snapshots show the rod, and the bent limb differs from the straight.
  kt_add_rostest_node(test_marker_snapshot test/render/test_marker_snapshot.cpp LIBRARIES kt_marker_render)
  if(TARGET tests)
    add_dependencies(tests marker_snapshot_node)
  endif()
  add_rostest(test/render/marker_snapshot.test DEPENDENCIES marker_snapshot_node test_marker_snapshot)

  # rviz loads config/limb.rviz under xvfb-run (skipped, and says why, without xvfb-run or rviz).
  kt_add_pyunit(test/render/test_rviz_smoke.py)
endif()

# ---- waypoints, record/replay ----
# waypoint_player (goal trajectories on kt/goal over the ROS-free kt_waypoints), the tracking-error report live
# (tracking_report_node) and offline on a bag (kt_bag_report), both over the ROS-free kt_tracking.
add_library(kt_waypoints STATIC src/waypoints/trajectory.cpp)
target_include_directories(kt_waypoints PUBLIC src)
target_link_libraries(kt_waypoints PUBLIC kt_cosserat_sim::kt_cosserat_model kt_common::kt_common)
add_library(kt_tracking STATIC src/bag_report/tracking.cpp)
target_include_directories(kt_tracking PUBLIC src)
target_link_libraries(kt_tracking PUBLIC kt_common::kt_common)  # the tools' file-writing rules

# kt_session_bag: kt_bag_report's reader of a session bag, over kt_cosserat_sim's checked bag input.
add_library(kt_session_bag STATIC src/bag_report/session_bag.cpp)
# rosbag too: the reader uses it itself, beside the checked input.
target_link_libraries(kt_session_bag PUBLIC kt_tracking kt_cosserat_sim::kt_bag_input ${catkin_LIBRARIES})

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
target_link_libraries(play_to_end kt_end_parent_launch kt_cosserat_sim::kt_bag_input ${catkin_LIBRARIES})
install(TARGETS play_to_end RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  # Shapes, the reachable shell, the waypoint file's errors, random points as simulator tips; the pairing.
  kt_add_gtest(test_waypoints test/waypoints/test_trajectory.cpp test/waypoints/test_tracking.cpp
               LIBRARIES kt_waypoints kt_tracking)
  # kt_bag_report as a process on bags written by the test (no master): --csv's refusals, a failed write, NaN goals,
  # a topic of the wrong type.
  kt_add_gtest(test_kt_bag_report test/waypoints/test_kt_bag_report.cpp LIBRARIES kt_common::kt_common
               ${catkin_LIBRARIES} INCLUDE_DIRS ${catkin_INCLUDE_DIRS} TOOLS kt_bag_report)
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
  kt_add_rostest_node(test_friction_demo_output test/waypoints/test_friction_demo_output.cpp LIBRARIES kt_marker_render)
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
  kt_add_rostest_node(test_bringup_nodelet test/nodelet/test_bringup_nodelet.cpp)
  # The nodelet libraries it loads come from the normal build of the workspace (kt_inverse, kt_cosserat_sim).
  add_rostest(test/nodelet/bringup_nodelet.test DEPENDENCIES test_bringup_nodelet)
  # bringup_nodelet.launch against bringup.launch and limb_sim.launch: the same arguments and parameters (offline).
  kt_add_pyunit(test/nodelet/test_nodelet_launch.py)
endif()

# ---- sensor inputs of a real limb ----
# limb_state_assembler: a mocap tip (PoseStamped) and load-cell tensions (JointState or TendonForces) to
# kt/limb_state; a thin node over the ROS-free kt_limb_state_assembler (checks, staleness, health) and the
# message_filters pairing (tip_tension_pairing.hpp). docs/real_limb.md, launch/real_limb.launch.
add_library(kt_limb_state_assembler STATIC src/sensors/limb_state_assembler.cpp)
target_include_directories(kt_limb_state_assembler PUBLIC src/sensors)
target_link_libraries(kt_limb_state_assembler PUBLIC kt_cosserat_sim::kt_cosserat_model)  # its Eigen include directory
add_executable(limb_state_assembler src/sensors/limb_state_assembler_node.cpp src/sensors/assembler_parameters.cpp)
target_include_directories(limb_state_assembler PRIVATE ${catkin_INCLUDE_DIRS})
target_link_libraries(limb_state_assembler kt_limb_state_assembler ${catkin_LIBRARIES})
add_dependencies(limb_state_assembler ${catkin_EXPORTED_TARGETS})
install(TARGETS limb_state_assembler RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  # No master: the checks (names, bad input, stamps), the tip offset, pairing limits and staleness, the health;
  # the approximate-time pairing over message_filters.
  kt_add_gtest(test_limb_state_assembler test/sensors/test_limb_state_assembler.cpp
               test/sensors/test_tip_tension_pairing.cpp LIBRARIES kt_limb_state_assembler ${catkin_LIBRARIES}
               INCLUDE_DIRS ${catkin_INCLUDE_DIRS})
endif()

if(CATKIN_ENABLE_TESTING)
  # The real-limb path under rostest (launch/real_limb.launch): a simulated limb with E x1.2 behind a mocap-like tip
  # (1 mm noise, 20 ms delay) and JointState tensions, the assembler, kt_inverse_node: goals within 2 mm of the true
  # tip.
  kt_add_rostest_node(test_real_limb test/real_limb/test_real_limb.cpp LIBRARIES kt_cosserat_sim::kt_limb_file)
  if(TARGET tests)
    add_dependencies(tests limb_state_assembler)
  endif()
  add_rostest(test/real_limb/real_limb.test DEPENDENCIES limb_state_assembler test_real_limb)
  # The same with the marker off the tip (tip_offset) and the mocap pose in limb_base.
  add_rostest(test/real_limb/real_limb_offset.test DEPENDENCIES limb_state_assembler test_real_limb)
  # A hysteretic limb (tendon friction 0.2, E x1.2) on the same path: goals of other histories within 1 mm.
  add_rostest(test/real_limb/real_limb_friction.test DEPENDENCIES limb_state_assembler test_real_limb)
  # The assembler alone: TendonForces tensions, tips through tf2 with an offset, no tips -> no state and a WARN.
  kt_add_rostest_node(test_assembler_node test/sensors/test_assembler_node.cpp)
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
  kt_add_rostest_node(test_two_limbs test/two_limbs/test_two_limbs.cpp LIBRARIES kt_cosserat_sim::kt_limb_file)
  if(TARGET tests)
    add_dependencies(tests clicked_goal_relay)
  endif()
  add_rostest(test/two_limbs/two_limbs.test DEPENDENCIES clicked_goal_relay test_two_limbs)
endif()

# ---- fuzz runs (sanitizer build only: tools/sanitize.sh, docs/sanitizers_and_fuzzing.md) ----
if(KT_SANITIZE AND CATKIN_ENABLE_TESTING)
  kt_add_fuzz_target(waypoints 300000 LIBRARIES kt_waypoints)
  kt_add_fuzz_target(tendon_sequence 100000 LIBRARIES kt_tendon_sequence)
  kt_add_fuzz_target(session_bag 3000 LIBRARIES kt_session_bag)
endif()

cmake_minimum_required(VERSION 3.16)
project(kt_bringup)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release)
endif()
add_compile_options(-Wall -Wextra)

find_package(catkin REQUIRED COMPONENTS roscpp kt_msgs)

catkin_package(CATKIN_DEPENDS roscpp kt_msgs)

# The scripted tendon sequence (CSV in), the tip record (CSV and table out): ROS-free, unit-tested.
add_library(kt_tendon_sequence STATIC src/tendon_sequence.cpp)
target_include_directories(kt_tendon_sequence PUBLIC src)

add_executable(tendon_sequence_player src/tendon_sequence_player.cpp)
target_include_directories(tendon_sequence_player PRIVATE ${catkin_INCLUDE_DIRS})
target_link_libraries(tendon_sequence_player kt_tendon_sequence ${catkin_LIBRARIES})
add_dependencies(tendon_sequence_player ${catkin_EXPORTED_TARGETS})

install(TARGETS tendon_sequence_player RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY config launch urdf DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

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

  # config/limb.yaml holds every parameter of limb_sim_node at the library's default (Python unittest, offline;
  # registered like the workspace's kt_add_pyunit, which this package cannot rely on when built alone).
  catkin_run_tests_target("pyunit" test_limb_yaml "pyunit-test_limb_yaml.xml"
    COMMAND "${PYTHON_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test/test_limb_yaml.py --gtest_output=xml:${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/pyunit-test_limb_yaml.xml"
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})

  # demo.launch end to end (simulator + player, a short sequence): the CSV it writes matches /kt/limb_state.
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

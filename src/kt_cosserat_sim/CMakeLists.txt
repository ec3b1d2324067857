cmake_minimum_required(VERSION 3.16)
project(kt_cosserat_sim)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release)
endif()
add_compile_options(-Wall -Wextra)

find_package(catkin REQUIRED COMPONENTS roscpp kt_msgs geometry_msgs visualization_msgs tf2_ros tf2_msgs sensor_msgs
             diagnostic_msgs dynamic_reconfigure)
find_package(Eigen3 REQUIRED)

# The Python package kt_cosserat_sim (setup.py, python/): output_file, how the Python tools (make_calibration_samples
# here, kt_inverse's kt_make_model) write files, with kt_output_file's rules (docs/tools.md).
catkin_python_setup()

# limb_sim_node's live parameters (cfg/LimbSim.cfg -> kt_cosserat_sim/LimbSimConfig.h, limb_sim_reconfigure.hpp);
# after catkin_python_setup, before catkin_package (dynamic_reconfigure's rule).
generate_dynamic_reconfigure_options(cfg/LimbSim.cfg)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES kt_cosserat_model kt_limb_file
  CATKIN_DEPENDS kt_msgs geometry_msgs
  DEPENDS EIGEN3
  CFG_EXTRAS kt_cosserat_sim-extras.cmake  # kt_cosserat_sim_LIMB_YAML: the shipped limb file, for other packages' tests
)

# ---- ROS-free model library (Eigen only) ----
add_library(kt_cosserat_model
  src/forward_solver.cpp
  src/lie_group.cpp
  src/limb_parameters.cpp
  src/rod_solution.cpp
  src/section_equilibrium.cpp
  src/shooting_solver.cpp
  src/tapered_rod.cpp
  src/tendon_friction.cpp
  src/two_stage_solver.cpp
)
target_include_directories(kt_cosserat_model PUBLIC include ${EIGEN3_INCLUDE_DIRS})

# kt_limb_file: the limb description file (include/kt_cosserat_sim/limb_file.hpp, docs/limb_file.md), read by every
# tool (--limb FILE) and written by kt_calibrate and kt_dataset; ROS-free (yaml-cpp). PIC: linked into kt_inverse's
# shared libraries too.
find_package(yaml-cpp REQUIRED)
add_library(kt_limb_file STATIC src/limb_file.cpp)
set_target_properties(kt_limb_file PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_link_libraries(kt_limb_file PUBLIC kt_cosserat_model yaml-cpp)

# ---- command-line tools ----
# kt_forward (tensions on stdin, tip on stdout) and kt_dataset (the paper's dataset to HDF5), over small testable
# units: kt_cli_tools (flags, line parsing, dataset generation, Table I) and kt_dataset_hdf5 (the HDF5 writer).
find_package(Threads REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C CXX)
# kt_output_file: how every tool writes its output files (refuses existing files without --force, devices, FIFOs,
# symbolic links, the tool's inputs and its other outputs; a temporary file of a unique name renamed on success).
# ROS-free, also linked by kt_inverse's and kt_bringup's tools; PIC: linked into kt_inverse's shared libraries too
# (the weights and PNG writers).
add_library(kt_output_file STATIC tools/output_file.cpp)
set_target_properties(kt_output_file PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(kt_output_file PUBLIC tools)
add_library(kt_cli_tools STATIC
  tools/model_flags.cpp
  tools/forward_cli.cpp
  tools/dataset.cpp
  tools/dataset_cli.cpp
  tools/table_one.cpp
)
target_include_directories(kt_cli_tools PUBLIC tools)
target_link_libraries(kt_cli_tools PUBLIC kt_cosserat_model kt_limb_file kt_output_file Threads::Threads)
add_library(kt_dataset_hdf5 STATIC tools/dataset_hdf5.cpp)
target_include_directories(kt_dataset_hdf5 SYSTEM PUBLIC ${HDF5_INCLUDE_DIRS})
target_compile_definitions(kt_dataset_hdf5 PUBLIC ${HDF5_DEFINITIONS} ${HDF5_CXX_DEFINITIONS})
target_link_libraries(kt_dataset_hdf5 PUBLIC kt_cli_tools ${HDF5_CXX_LIBRARIES} ${HDF5_LIBRARIES})

add_executable(kt_forward tools/kt_forward.cpp)
target_link_libraries(kt_forward kt_cli_tools)
add_executable(kt_dataset tools/kt_dataset.cpp)
target_link_libraries(kt_dataset kt_dataset_hdf5)
install(TARGETS kt_forward kt_dataset RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  catkin_add_gtest(test_output_file test/test_output_file.cpp)
  if(TARGET test_output_file)
    target_link_libraries(test_output_file kt_output_file GTest::gtest_main)
  endif()
  catkin_add_gtest(test_limb_file test/test_limb_file.cpp)
  if(TARGET test_limb_file)
    target_link_libraries(test_limb_file kt_limb_file GTest::gtest_main)
    target_compile_definitions(test_limb_file PRIVATE
                               KT_LIMB_YAML="${CMAKE_CURRENT_SOURCE_DIR}/config/limb.yaml")
  endif()
  catkin_add_gtest(test_forward_cli test/test_forward_cli.cpp)
  if(TARGET test_forward_cli)
    target_link_libraries(test_forward_cli kt_cli_tools GTest::gtest_main)
    target_compile_definitions(test_forward_cli PRIVATE KT_FORWARD_BINARY="$<TARGET_FILE:kt_forward>")
    add_dependencies(test_forward_cli kt_forward)
  endif()
  catkin_add_gtest(test_dataset test/test_dataset.cpp)
  if(TARGET test_dataset)
    target_link_libraries(test_dataset kt_dataset_hdf5 GTest::gtest_main)
    target_compile_definitions(test_dataset PRIVATE KT_DATASET_BINARY="$<TARGET_FILE:kt_dataset>")
    add_dependencies(test_dataset kt_dataset)
  endif()
endif()

# ---- simulated-limb node ----
# limb_sim_node: a thin ROS adapter (src/node/limb_sim_node.cpp) over kt_cosserat_model. The message building
# (conversions, markers), the parameters and the URDF reading are small units in kt_limb_sim_adapter, unit-tested
# without a master; the node itself is tested by rostest (test/limb_sim_*.test).
find_package(urdfdom REQUIRED)  # liburdfdom-dev: urdf::parseURDF, to read robot_description
# kt_ros_node_helpers: header-only pieces of the ROS nodes (here and kt_inverse_node): the reader of a node's
# private parameters (include/kt_cosserat_sim/ros_parameter_reader.hpp) and the markers' building blocks
# (ros_markers.hpp); the ROS-free kt_cosserat_model does not use them.
add_library(kt_ros_node_helpers INTERFACE)
target_include_directories(kt_ros_node_helpers INTERFACE include ${catkin_INCLUDE_DIRS})
target_link_libraries(kt_ros_node_helpers INTERFACE ${catkin_LIBRARIES})
add_library(kt_limb_sim_adapter STATIC
  src/node/limb_description.cpp
  src/node/limb_sim_parameters.cpp
  src/node/limb_state_conversions.cpp
  src/node/rod_markers.cpp
  src/node/sensor_outputs.cpp
  src/node/limb_sim_live_settings.cpp
  src/node/tendon_joint_state.cpp
)
target_include_directories(kt_limb_sim_adapter PUBLIC src/node ${catkin_INCLUDE_DIRS} ${urdfdom_INCLUDE_DIRS})
target_link_libraries(kt_limb_sim_adapter PUBLIC kt_cosserat_model kt_limb_file kt_ros_node_helpers ${catkin_LIBRARIES}
                      ${urdfdom_LIBRARIES})
add_dependencies(kt_limb_sim_adapter ${catkin_EXPORTED_TARGETS})

# kt_limb_sim_node_core: the node's ROS side (limb_sim_node.hpp), shared by the executable and the nodelet.
add_library(kt_limb_sim_node_core STATIC src/node/limb_sim_node.cpp src/node/limb_sim_reconfigure.cpp)
add_dependencies(kt_limb_sim_node_core ${PROJECT_NAME}_gencfg)
target_link_libraries(kt_limb_sim_node_core PUBLIC kt_limb_sim_adapter)
add_executable(limb_sim_node src/node/limb_sim_main.cpp)
target_link_libraries(limb_sim_node kt_limb_sim_node_core)
install(TARGETS limb_sim_node RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
# kt_position_independent_closure(TARGET): POSITION_INDEPENDENT_CODE on every static library TARGET links, directly
# or through other targets, so that TARGET, a shared library (a nodelet), can link them. Deferred to the end of the
# calling CMakeLists.txt, when the link lists are complete; also used by kt_inverse.
function(kt_position_independent_closure target)
  # EVAL: a deferred call's arguments are otherwise expanded when it runs, outside this function
  cmake_language(EVAL CODE "cmake_language(DEFER CALL _kt_position_independent_closure [[${target}]])")
endfunction()
function(_kt_position_independent_closure target)
  set(seen "")
  set(queue ${target})
  while(queue)
    list(POP_FRONT queue item)
    string(REGEX REPLACE "^\\$<LINK_ONLY:(.*)>$" "\\1" item "${item}")  # a static library's PRIVATE dependency
    if(NOT TARGET "${item}" OR item IN_LIST seen)
      continue()
    endif()
    list(APPEND seen ${item})
    get_target_property(imported ${item} IMPORTED)
    if(imported)
      continue()
    endif()
    get_target_property(type ${item} TYPE)
    if(type STREQUAL "STATIC_LIBRARY")
      set_target_properties(${item} PROPERTIES POSITION_INDEPENDENT_CODE ON)
    endif()
    foreach(property LINK_LIBRARIES INTERFACE_LINK_LIBRARIES)
      get_target_property(libraries ${item} ${property})
      if(libraries)
        list(APPEND queue ${libraries})
      endif()
    endforeach()
  endwhile()
endfunction()
# kt_limb_sim_nodelet (nodelet_plugins.xml): kt_cosserat_sim/LimbSimNodelet, the node in a nodelet manager
# (kt_bringup/launch/bringup_nodelet.launch).
# Found here, not as catkin components: only the nodelet libraries build with them.
find_package(nodelet REQUIRED)  # libnodeletlib-dev (its pluginlib, pluginlib-dev, with it)
add_library(kt_limb_sim_nodelet SHARED src/node/limb_sim_nodelet.cpp)
target_include_directories(kt_limb_sim_nodelet PRIVATE ${nodelet_INCLUDE_DIRS})
target_link_libraries(kt_limb_sim_nodelet kt_limb_sim_node_core ${nodelet_LIBRARIES})
kt_position_independent_closure(kt_limb_sim_nodelet)
install(TARGETS kt_limb_sim_nodelet LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
install(FILES nodelet_plugins.xml DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
# The shipped limb: its limb file (config/limb.yaml), the node's own parameters (config/limb_sim.yaml), its URDF
# (urdf/limb.urdf) and launch/limb_sim.launch, which loads them with scripts/limb_urdf.py (the URDF of one limb of
# several: prefixed links, a moved mount).
install(DIRECTORY config launch urdf DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(PROGRAMS scripts/limb_urdf.py DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION}/scripts)

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  find_package(roslaunch REQUIRED)
  # launch/limb_sim.launch parses and names existing packages, nodes and files.
  roslaunch_add_file_check(launch)
  # config/limb.yaml (the limb file) and config/limb_sim.yaml (the node's own keys) hold every parameter of
  # limb_sim_node, each in one of them, at the library's default (offline).
  catkin_run_tests_target("pyunit" test_limb_yaml "pyunit-test_limb_yaml.xml"
    COMMAND "${PYTHON_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test/test_limb_yaml.py --gtest_output=xml:${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/pyunit-test_limb_yaml.xml"
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
  # limb_urdf.py: the prefixed links, the moved mount, the unchanged default, its refusals (offline).
  catkin_run_tests_target("pyunit" test_limb_urdf "pyunit-test_limb_urdf.xml"
    COMMAND "${PYTHON_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test/test_limb_urdf.py --gtest_output=xml:${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/pyunit-test_limb_urdf.xml"
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
  # Units, no master: conversions, markers, URDF reading, parameter validation, the mocap-like sampler and delay.
  catkin_add_gtest(test_limb_sim_units
    test/test_limb_state_conversions.cpp
    test/test_rod_markers.cpp
    test/test_limb_description.cpp
    test/test_limb_sim_parameters.cpp
    test/test_sensor_outputs.cpp
  )
  if(TARGET test_limb_sim_units)
    target_link_libraries(test_limb_sim_units kt_limb_sim_adapter GTest::gtest_main)
  endif()
  # The live parameters (dynamic_reconfigure) without a master: a set accepted or refused, the mocap noise changed.
  catkin_add_gtest(test_limb_sim_live_settings test/test_limb_sim_live_settings.cpp)
  if(TARGET test_limb_sim_live_settings)
    target_link_libraries(test_limb_sim_live_settings kt_limb_sim_adapter GTest::gtest_main)
  endif()

  # The node under rostest: commands in, the library's state out; NaN/negative/clamped commands; tip_pose and tf;
  # a failed solve (extensible law under co-contraction) keeps the last good shape; the republishing rate (hztest).
  add_executable(test_limb_sim_node EXCLUDE_FROM_ALL test/test_limb_sim_node.cpp)
  target_link_libraries(test_limb_sim_node kt_limb_sim_adapter GTest::gtest)
  if(TARGET tests)
    add_dependencies(tests test_limb_sim_node)
  endif()
  add_rostest(test/limb_sim_node.test DEPENDENCIES limb_sim_node test_limb_sim_node)
  add_rostest(test/limb_sim_failed_solve.test DEPENDENCIES limb_sim_node test_limb_sim_node)
  add_rostest(test/limb_sim_rate.test DEPENDENCIES limb_sim_node)
  # The live parameters through dynamic_reconfigure's Python client (test/test_limb_sim_live_parameters.py):
  # publish_rate 0 / 50, mocap noise 0 -> 1 mm, /diagnostics and rosparam, a NaN rate refused.
  add_rostest(test/limb_sim_live_parameters.test DEPENDENCIES limb_sim_node)
  # The limb as a limb file's text in one parameter (limb_yaml), as the launch files pass it: the tools' reader.
  add_executable(test_limb_yaml_parameter EXCLUDE_FROM_ALL test/test_limb_yaml_parameter.cpp)
  target_link_libraries(test_limb_yaml_parameter kt_limb_sim_adapter GTest::gtest)
  if(TARGET tests)
    add_dependencies(tests test_limb_yaml_parameter)
  endif()
  add_rostest(test/limb_yaml_parameter.test DEPENDENCIES test_limb_yaml_parameter)
endif()

# ---- kt_calibrate ----
# Fits the limb model to measured tips (docs/calibration.md). kt_calibration: the ROS-free core (Ceres from Debian's
# libceres-dev, Eigen, the forward solver), the CSV samples and the quasi-static pairing; kt_calibration_bag: the bag
# reader (rosbag and the messages); kt_calibrate_cli: the tool's flags and run, also called in-process by the tests
# (it checks a written URDF with limb_sim_node's reader).
find_package(Ceres REQUIRED)
find_package(rosbag REQUIRED)
find_package(sensor_msgs REQUIRED)
add_library(kt_calibration STATIC tools/calibration.cpp tools/calibration_samples.cpp)
target_include_directories(kt_calibration PUBLIC tools)
target_link_libraries(kt_calibration PUBLIC kt_cli_tools kt_limb_file Ceres::ceres)
# kt_bag_input: a bag's structure checked before rosbag opens it (bag_file_check.hpp) and its messages before they
# are built (bag_messages.hpp), with their bounds; read by kt_calibrate and kt_bringup's kt_bag_report.
find_package(BZip2 REQUIRED)
find_package(roslz4 REQUIRED)
add_library(kt_bag_input STATIC src/bag/bag_file_check.cpp src/bag/bag_messages.cpp)
target_include_directories(kt_bag_input PUBLIC include ${catkin_INCLUDE_DIRS} ${rosbag_INCLUDE_DIRS}
                           ${sensor_msgs_INCLUDE_DIRS} PRIVATE ${roslz4_INCLUDE_DIRS})
target_link_libraries(kt_bag_input PUBLIC kt_cosserat_model ${rosbag_LIBRARIES} ${catkin_LIBRARIES}
                      PRIVATE BZip2::BZip2 ${roslz4_LIBRARIES})
add_dependencies(kt_bag_input ${catkin_EXPORTED_TARGETS})
add_library(kt_calibration_bag STATIC tools/calibration_bag.cpp)
target_link_libraries(kt_calibration_bag PUBLIC kt_calibration kt_bag_input)
add_dependencies(kt_calibration_bag ${catkin_EXPORTED_TARGETS})
add_library(kt_calibrate_cli STATIC tools/calibrate_cli.cpp)
target_link_libraries(kt_calibrate_cli PUBLIC kt_calibration_bag kt_limb_sim_adapter)
add_executable(kt_calibrate tools/kt_calibrate.cpp)
target_link_libraries(kt_calibrate kt_calibrate_cli)
install(TARGETS kt_calibrate RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  # The fit (recovery, mount, every refusal), the CSV reader and the pairing rule: test_calibration; the tool end to
  # end on a CSV and on a bag written by the test: test_calibrate_cli.
  catkin_add_gtest(test_calibration test/test_calibration.cpp)
  if(TARGET test_calibration)
    target_link_libraries(test_calibration kt_calibration GTest::gtest_main)
  endif()
  # The bag input's checks on bags written by rosbag and then crafted: lengths, sizes, offsets, ids, each byte.
  catkin_add_gtest(test_bag_input test/test_bag_input.cpp)
  if(TARGET test_bag_input)
    target_include_directories(test_bag_input PRIVATE tools)
    target_link_libraries(test_bag_input kt_bag_input GTest::gtest_main)
  endif()
  catkin_add_gtest(test_calibrate_cli test/test_calibrate_cli.cpp)
  if(TARGET test_calibrate_cli)
    target_link_libraries(test_calibrate_cli kt_calibrate_cli GTest::gtest_main)
    target_compile_definitions(test_calibrate_cli PRIVATE KT_CALIBRATE_BINARY="$<TARGET_FILE:kt_calibrate>")
    add_dependencies(test_calibrate_cli kt_calibrate)
  endif()
  # scripts/make_calibration_samples end to end (its outputs, refused targets, its inputs never written; Python
  # unittest, like kt_add_pyunit), and the output_file module under it.
  catkin_run_tests_target("pyunit" test_make_calibration_samples "pyunit-test_make_calibration_samples.xml"
    COMMAND "${PYTHON_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test/test_make_calibration_samples.py --gtest_output=xml:${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/pyunit-test_make_calibration_samples.xml"
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
endif()

# ---- benchmarks ----
# bench_cosserat (Google Benchmark): microseconds per solve and dataset throughput. A normal target, not a test:
#   devel/lib/kt_cosserat_sim/bench_cosserat
find_package(benchmark QUIET)
if(benchmark_FOUND)
  add_executable(bench_cosserat bench/bench_cosserat.cpp)
  target_link_libraries(bench_cosserat kt_cli_tools benchmark::benchmark)
else()
  message(STATUS "kt_cosserat_sim: Google Benchmark (libbenchmark-dev) not found, bench_cosserat not built")
endif()

# ---- tests ----
if(CATKIN_ENABLE_TESTING)
  catkin_add_gtest(test_cosserat_model
    test/test_analytic_arc.cpp
    test/test_equilibrium.cpp
    test/test_extensible_law.cpp
    test/test_solver_properties.cpp
    test/test_tendon_friction.cpp
    test/test_tendon_stick.cpp
    test/test_worked_examples.cpp
  )
  # Debian's catkin_add_gtest links GTest::gtest only (no main()): gtest_main supplies it.
  target_link_libraries(test_cosserat_model kt_cosserat_model GTest::gtest_main)
endif()

install(TARGETS kt_cosserat_model kt_limb_file
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})

cmake_minimum_required(VERSION 3.16)
project(kt_cosserat_sim)

find_package(catkin REQUIRED COMPONENTS kt_common roscpp kt_msgs geometry_msgs visualization_msgs tf2_ros tf2_msgs sensor_msgs
             diagnostic_msgs dynamic_reconfigure rosbag)
kt_package_defaults()  # kt_common's CMake helpers
kt_import_package_libraries(kt_common kt_common)
find_package(Eigen3 REQUIRED)

# The Python package kt_cosserat_sim (setup.py, python/): output_file, how the Python tools (make_calibration_samples
# here, kt_inverse's kt_make_model) write files, with kt_output_file's rules (docs/tools.md); input_file, how
# kt_inverse's figure scripts read theirs.
catkin_python_setup()

# limb_sim_node's live parameters (cfg/LimbSim.cfg -> kt_cosserat_sim/LimbSimConfig.h, limb_sim_reconfigure.hpp);
# after catkin_python_setup, before catkin_package (dynamic_reconfigure's rule).
generate_dynamic_reconfigure_options(cfg/LimbSim.cfg)

find_package(HDF5 REQUIRED COMPONENTS C CXX)  # before catkin_package, which exports it

# The libraries other packages link (shared; their headers in include/kt_cosserat_sim/): the model, the limb file,
# the tools' flags and dataset (kt_cli_tools), the dataset's HDF5 file, the calibration, the checked bag input and
# the simulated limb's ROS pieces (parameters, sensor outputs, tendon joint states).
catkin_package(
  INCLUDE_DIRS include
  LIBRARIES kt_cosserat_model kt_limb_file kt_cli_tools kt_dataset_hdf5 kt_calibration kt_bag_input kt_limb_sim_adapter
  CATKIN_DEPENDS kt_common kt_msgs geometry_msgs roscpp sensor_msgs visualization_msgs rosbag
  DEPENDS EIGEN3 HDF5
  # CFG_EXTRAS: what each exported library is built on; kt_cosserat_sim_LIMB_YAML, the shipped limb file, for
  # other packages' tests
  CFG_EXTRAS kt_cosserat_sim-libraries.cmake kt_cosserat_sim-extras.cmake
)

# ---- ROS-free model library (Eigen only) ----
add_library(kt_cosserat_model SHARED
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
# tool (--limb FILE) and written by kt_calibrate and kt_dataset; ROS-free (yaml-cpp).
find_package(yaml-cpp REQUIRED)
add_library(kt_limb_file SHARED src/limb_file.cpp)
target_link_libraries(kt_limb_file PUBLIC kt_cosserat_model PRIVATE yaml-cpp)

# ---- command-line tools ----
# kt_forward (tensions on stdin, tip on stdout) and kt_dataset (the paper's dataset to HDF5), over small testable
# units: kt_cli_tools (flags, line parsing, dataset generation, Table I) and kt_dataset_hdf5 (the HDF5 writer).
find_package(Threads REQUIRED)
# Every tool writes its outputs with kt_common's output-file rules (kt_common/output_file.hpp).
add_library(kt_cli_tools SHARED
  tools/model_flags.cpp
  tools/forward_cli.cpp
  tools/dataset.cpp
  tools/dataset_cli.cpp
  tools/table_one.cpp
)
target_include_directories(kt_cli_tools PRIVATE tools)
target_link_libraries(kt_cli_tools PUBLIC kt_cosserat_model kt_limb_file kt_common::kt_common PRIVATE Threads::Threads)
add_library(kt_dataset_hdf5 SHARED tools/dataset_hdf5.cpp)
# HDF5 public: the dataset's readers use its C++ API too (exported with the package: catkin_package(DEPENDS HDF5)).
target_include_directories(kt_dataset_hdf5 SYSTEM PUBLIC ${HDF5_INCLUDE_DIRS})
target_compile_definitions(kt_dataset_hdf5 PUBLIC ${HDF5_DEFINITIONS} ${HDF5_CXX_DEFINITIONS})
target_link_libraries(kt_dataset_hdf5 PUBLIC kt_cli_tools ${HDF5_CXX_LIBRARIES} ${HDF5_LIBRARIES})

add_executable(kt_forward tools/kt_forward.cpp)
target_link_libraries(kt_forward kt_cli_tools)
add_executable(kt_dataset tools/kt_dataset.cpp)
target_include_directories(kt_dataset PRIVATE tools)
target_link_libraries(kt_dataset kt_dataset_hdf5)
install(TARGETS kt_forward kt_dataset RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  kt_add_gtest(test_limb_file test/test_limb_file.cpp LIBRARIES kt_limb_file
               DEFINITIONS KT_LIMB_YAML="${CMAKE_CURRENT_SOURCE_DIR}/config/limb.yaml")
  kt_add_gtest(test_forward_cli test/test_forward_cli.cpp LIBRARIES kt_cli_tools INCLUDE_DIRS tools TOOLS kt_forward)
  kt_add_gtest(test_dataset test/test_dataset.cpp LIBRARIES kt_dataset_hdf5 INCLUDE_DIRS tools TOOLS kt_dataset)
endif()

# ---- simulated-limb node ----
# limb_sim_node: a thin ROS adapter (src/node/limb_sim_node.cpp) over kt_cosserat_model. The message building
# (conversions, markers), the parameters and the URDF reading are small units in kt_limb_sim_adapter, unit-tested
# without a master; the node itself is tested by rostest (test/limb_sim_*.test).
find_package(urdfdom REQUIRED)  # liburdfdom-dev: urdf::parseURDF, to read robot_description
# Header-only pieces of the ROS nodes (here, kt_inverse_node, kt_bringup's nodes): the reader of a node's private
# parameters (include/kt_cosserat_sim/ros_parameter_reader.hpp) and the markers' building blocks (ros_markers.hpp);
# the ROS-free kt_cosserat_model does not use them.
add_library(kt_limb_sim_adapter SHARED
  src/node/limb_description.cpp
  src/node/limb_sim_parameters.cpp
  src/node/limb_state_conversions.cpp
  src/node/rod_markers.cpp
  src/node/sensor_outputs.cpp
  src/node/limb_sim_live_settings.cpp
  src/node/tendon_joint_state.cpp
)
target_include_directories(kt_limb_sim_adapter PUBLIC include ${catkin_INCLUDE_DIRS} PRIVATE ${urdfdom_INCLUDE_DIRS})
target_link_libraries(kt_limb_sim_adapter PUBLIC kt_cosserat_model kt_limb_file ${catkin_LIBRARIES}
                      PRIVATE ${urdfdom_LIBRARIES})
add_dependencies(kt_limb_sim_adapter ${catkin_EXPORTED_TARGETS})

# kt_limb_sim_node_core: the node's ROS side (limb_sim_node.hpp), shared by the executable and the nodelet.
add_library(kt_limb_sim_node_core STATIC src/node/limb_sim_node.cpp src/node/limb_sim_reconfigure.cpp)
add_dependencies(kt_limb_sim_node_core ${PROJECT_NAME}_gencfg)
target_link_libraries(kt_limb_sim_node_core PUBLIC kt_limb_sim_adapter)
add_executable(limb_sim_node src/node/limb_sim_main.cpp)
target_link_libraries(limb_sim_node kt_limb_sim_node_core)
install(TARGETS limb_sim_node RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
# kt_limb_sim_nodelet (nodelet_plugins.xml): kt_cosserat_sim/LimbSimNodelet, the node in a nodelet manager
# (kt_bringup/launch/bringup_nodelet.launch).
# Found here, not as catkin components: only the nodelet libraries build with them.
find_package(nodelet REQUIRED)  # libnodeletlib-dev (its pluginlib, pluginlib-dev, with it)
add_library(kt_limb_sim_nodelet SHARED src/node/limb_sim_nodelet.cpp)
target_include_directories(kt_limb_sim_nodelet PRIVATE ${nodelet_INCLUDE_DIRS})
target_link_libraries(kt_limb_sim_nodelet kt_limb_sim_node_core ${nodelet_LIBRARIES})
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
  kt_add_pyunit(test/test_limb_yaml.py)
  # limb_urdf.py: the prefixed links, the moved mount, the unchanged default, its refusals (offline).
  kt_add_pyunit(test/test_limb_urdf.py)
  # Units, no master: conversions, markers, URDF reading, parameter validation, the mocap-like sampler and delay.
  kt_add_gtest(test_limb_sim_units test/test_limb_state_conversions.cpp test/test_rod_markers.cpp
               test/test_limb_description.cpp test/test_limb_sim_parameters.cpp test/test_sensor_outputs.cpp
               LIBRARIES kt_limb_sim_adapter INCLUDE_DIRS src/node)
  # The live parameters (dynamic_reconfigure) without a master: a set accepted or refused, the mocap noise changed.
  kt_add_gtest(test_limb_sim_live_settings test/test_limb_sim_live_settings.cpp LIBRARIES kt_limb_sim_adapter
               INCLUDE_DIRS src/node)

  # The node under rostest: commands in, the library's state out; NaN/negative/clamped commands; tip_pose and tf;
  # a failed solve (extensible law under co-contraction) keeps the last good shape; the republishing rate (hztest).
  kt_add_rostest_node(test_limb_sim_node test/test_limb_sim_node.cpp LIBRARIES kt_limb_sim_adapter
                      INCLUDE_DIRS src/node)
  add_rostest(test/limb_sim_node.test DEPENDENCIES limb_sim_node test_limb_sim_node)
  add_rostest(test/limb_sim_failed_solve.test DEPENDENCIES limb_sim_node test_limb_sim_node)
  add_rostest(test/limb_sim_rate.test DEPENDENCIES limb_sim_node)
  # The live parameters through dynamic_reconfigure's Python client (test/test_limb_sim_live_parameters.py):
  # publish_rate 0 / 50, mocap noise 0 -> 1 mm, /diagnostics and rosparam, a NaN rate refused.
  add_rostest(test/limb_sim_live_parameters.test DEPENDENCIES limb_sim_node)
  # The limb as a limb file's text in one parameter (limb_yaml), as the launch files pass it: the tools' reader.
  kt_add_rostest_node(test_limb_yaml_parameter test/test_limb_yaml_parameter.cpp LIBRARIES kt_limb_sim_adapter)
  add_rostest(test/limb_yaml_parameter.test DEPENDENCIES test_limb_yaml_parameter)
endif()

# ---- kt_calibrate ----
# Fits the limb model to measured tips (docs/calibration.md). kt_calibration: the ROS-free core (Ceres from Debian's
# libceres-dev, Eigen, the forward solver), the CSV samples and the quasi-static pairing; kt_calibration_bag: the bag
# reader (rosbag and the messages); kt_calibrate_cli: the tool's flags and run, also called in-process by the tests
# (it checks a written URDF with limb_sim_node's reader).
find_package(Ceres REQUIRED)
add_library(kt_calibration SHARED tools/calibration.cpp tools/calibration_samples.cpp)
target_link_libraries(kt_calibration PUBLIC kt_cli_tools kt_limb_file PRIVATE Ceres::ceres)
# kt_bag_input: a bag's structure checked before rosbag opens it (bag_file_check.hpp) and its messages before they
# are built (bag_messages.hpp), with their bounds; read by kt_calibrate and kt_bringup's kt_bag_report.
find_package(BZip2 REQUIRED)
find_package(roslz4 REQUIRED)
add_library(kt_bag_input SHARED src/bag/bag_file_check.cpp src/bag/bag_messages.cpp)
target_include_directories(kt_bag_input PUBLIC include ${catkin_INCLUDE_DIRS} PRIVATE ${roslz4_INCLUDE_DIRS})
target_link_libraries(kt_bag_input PUBLIC kt_cosserat_model ${catkin_LIBRARIES}
                      PRIVATE BZip2::BZip2 ${roslz4_LIBRARIES})
add_dependencies(kt_bag_input ${catkin_EXPORTED_TARGETS})
add_library(kt_calibration_bag STATIC tools/calibration_bag.cpp)
target_link_libraries(kt_calibration_bag PUBLIC kt_calibration kt_bag_input)
add_dependencies(kt_calibration_bag ${catkin_EXPORTED_TARGETS})
add_library(kt_calibrate_cli STATIC tools/calibrate_cli.cpp)
target_link_libraries(kt_calibrate_cli PUBLIC kt_calibration_bag kt_limb_sim_adapter)
target_include_directories(kt_calibrate_cli PUBLIC tools)
add_executable(kt_calibrate tools/kt_calibrate.cpp)
target_link_libraries(kt_calibrate kt_calibrate_cli)
install(TARGETS kt_calibrate RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
# Synthetic measurements for kt_calibrate (docs/calibration.md); rosrun finds the source script in the devel space.
install(PROGRAMS scripts/make_calibration_samples DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  # The fit (recovery, mount, every refusal), the CSV reader and the pairing rule: test_calibration; the tool end to
  # end on a CSV and on a bag written by the test: test_calibrate_cli.
  kt_add_gtest(test_calibration test/test_calibration.cpp LIBRARIES kt_calibration)
  # The bag input's checks on bags written by rosbag and then crafted: lengths, sizes, offsets, ids, each byte.
  kt_add_gtest(test_bag_input test/test_bag_input.cpp LIBRARIES kt_bag_input kt_common::kt_common)
  kt_add_gtest(test_calibrate_cli test/test_calibrate_cli.cpp LIBRARIES kt_calibrate_cli TOOLS kt_calibrate)
  # scripts/make_calibration_samples end to end (its outputs, refused targets, its inputs never written), and the
  # output_file module under it.
  kt_add_pyunit(test/test_make_calibration_samples.py)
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
  kt_add_gtest(test_cosserat_model test/test_analytic_arc.cpp test/test_equilibrium.cpp test/test_extensible_law.cpp
               test/test_solver_properties.cpp test/test_tendon_friction.cpp test/test_tendon_stick.cpp
               test/test_worked_examples.cpp LIBRARIES kt_cosserat_model)
endif()

kt_install_package_libraries(kt_cosserat_model kt_limb_file kt_cli_tools kt_dataset_hdf5 kt_calibration kt_bag_input
                             kt_limb_sim_adapter)

# ---- fuzz runs (sanitizer build only: tools/sanitize.sh, docs/sanitizers_and_fuzzing.md) ----
if(KT_SANITIZE AND CATKIN_ENABLE_TESTING)
  kt_add_fuzz_target(limb_file 30000 LIBRARIES kt_limb_file)
  kt_add_fuzz_target(calibration_csv 100000 LIBRARIES kt_calibration)
  # libhdf5 1.10 asks malloc for sizes read from a damaged file before checking them against the file's end (a local
  # heap of 8 EiB) and leaks small blocks on some error paths: for this target malloc returns NULL above 64 MiB, as
  # such a request fails (or only reserves address space) outside the sanitizer too, and libhdf5 reports the error;
  # its leaks are suppressed. A C++ allocation above 64 MiB (operator new) and a leak of the reader stay findings.
  kt_add_fuzz_target(dataset_file 5000 LIBRARIES kt_dataset_hdf5 ENVIRONMENT
    "ASAN_OPTIONS=allocator_may_return_null=1:max_allocation_size_mb=64:hard_rss_limit_mb=2048:detect_leaks=1"
    "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/test/fuzz/lsan_libhdf5.supp"
    "UBSAN_OPTIONS=print_stacktrace=1:abort_on_error=1")
  kt_add_fuzz_target(calibration_bag 3000 LIBRARIES kt_calibration_bag)
endif()

cmake_minimum_required(VERSION 3.16)
project(kt_inverse)

find_package(catkin REQUIRED COMPONENTS kt_common kt_cosserat_sim roscpp kt_msgs geometry_msgs nav_msgs visualization_msgs diagnostic_msgs
             std_srvs tf2_ros tf2_geometry_msgs sensor_msgs dynamic_reconfigure actionlib)
kt_package_defaults()  # kt_common's CMake helpers
find_package(Eigen3 REQUIRED)
# What this package links of the packages below it, all exported by their catkin_package().
kt_import_package_libraries(kt_common kt_common)
kt_import_package_libraries(kt_cosserat_sim kt_cosserat_model kt_limb_file kt_cli_tools kt_dataset_hdf5 kt_calibration
                            kt_limb_sim_adapter)

# kt_inverse_node's live parameters (cfg/InverseNode.cfg -> kt_inverse/InverseNodeConfig.h, inverse_node_reconfigure.hpp).
generate_dynamic_reconfigure_options(cfg/InverseNode.cfg)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES kt_inverse_runtime kt_inverse_refiner
  CATKIN_DEPENDS kt_common kt_cosserat_sim roscpp kt_msgs geometry_msgs nav_msgs visualization_msgs diagnostic_msgs std_srvs tf2_ros
                 tf2_geometry_msgs actionlib
  DEPENDS EIGEN3
)

# ---- runtime (Eigen only) ----
# kt_inverse_runtime: model configuration, the weights file (docs/kt_weights_format.md), the Eigen inference of
# the GPT (window and stream variants) and the FFNN, seeded random weights for tests and benchmarks. No ROS, no
# libtorch. Portable by default (AVX2/FMA matrix kernels chosen at run time); the workspace's -DKT_NATIVE=ON builds
# everything with -march=native.
add_library(kt_inverse_runtime SHARED
  src/model_config.cpp
  src/weights_file.cpp
  src/gpt_runtime.cpp
  src/ffnn_runtime.cpp
  src/random_weights.cpp
  src/tension_predictor.cpp
)
target_include_directories(kt_inverse_runtime PUBLIC include ${EIGEN3_INCLUDE_DIRS})
# writeWeights goes through kt_common's file writer (kt_common/output_file.hpp), as every tool's output does.
find_package(ZLIB REQUIRED)  # zlib1g-dev: the weights file's CRC-32
target_link_libraries(kt_inverse_runtime PRIVATE kt_common::kt_common ZLIB::ZLIB)
# The shipped trained models (models/*.ktw, see models/README.md): the installed share/kt_inverse/models found beside
# the library (dladdr), else this source folder's; $KT_INVERSE_MODEL_DIR overrides at run time.
target_compile_definitions(kt_inverse_runtime PRIVATE KT_INVERSE_MODEL_DIR="${CMAKE_CURRENT_SOURCE_DIR}/models")
target_link_libraries(kt_inverse_runtime PRIVATE ${CMAKE_DL_LIBS})

# ---- exact inverse kinematics (Eigen + kt_cosserat_sim's model) ----
# kt_inverse_refiner: TipRefiner (include/kt_inverse/tip_refiner.hpp, docs/exact_ik.md), the model-based refinement
# of a learned guess: bounded Gauss-Newton with the redundancy resolved in the Jacobian's null space, nearest
# reachable tip for unreachable goals. No ROS.
# ManeuverPlanner (include/kt_inverse/maneuver_planner.hpp): approach maneuvers under tendon friction; its
# experience, the solved maneuvers, as a file (maneuver_experience.hpp, read by kt_common's CSV reader).
add_library(kt_inverse_refiner SHARED src/tip_refiner.cpp src/maneuver_planner.cpp src/maneuver_experience.cpp)
target_include_directories(kt_inverse_refiner PUBLIC include ${EIGEN3_INCLUDE_DIRS})
target_link_libraries(kt_inverse_refiner PUBLIC kt_cosserat_sim::kt_cosserat_model PRIVATE kt_common::kt_common)
# kt_inverse_default_model: the shipped model run when none is given, chosen for the limb's tendon friction, and the
# shipped maneuver experience of the limb (include/kt_inverse/default_model.hpp; kt_ik, kt_evaluate,
# kt_inverse_node). No ROS.
add_library(kt_inverse_default_model STATIC src/default_model.cpp)
target_link_libraries(kt_inverse_default_model PUBLIC kt_inverse_runtime kt_inverse_refiner
                      kt_cosserat_sim::kt_limb_file)

# ---- trainer (libtorch) ----
# kt_train (trainer/): trains the GPT (window / stream) and the FFNN with Debian's libtorch on a kt_dataset HDF5 file
# and exports the weights file. libtorch is confined to the trainer's translation units (torch_models.cpp and
# train.cpp, about 30 s each to compile, and tension_loss.cpp); configuration parsing and data preparation
# (kt_trainer_data) do not include it.
find_package(Torch REQUIRED)  # libtorch-dev: /usr/share/cmake/Torch
# The dataset file is read with HDF5's C++ API here too (the trainer, kt_evaluate): kt_inverse_hdf5.
find_package(HDF5 REQUIRED COMPONENTS C CXX)
add_library(kt_inverse_hdf5 INTERFACE)
target_include_directories(kt_inverse_hdf5 SYSTEM INTERFACE ${HDF5_INCLUDE_DIRS})
target_compile_definitions(kt_inverse_hdf5 INTERFACE ${HDF5_DEFINITIONS} ${HDF5_CXX_DEFINITIONS})
target_link_libraries(kt_inverse_hdf5 INTERFACE kt_cosserat_sim::kt_dataset_hdf5 ${HDF5_CXX_LIBRARIES}
                      ${HDF5_LIBRARIES})
add_library(kt_trainer_data STATIC trainer/train_config.cpp trainer/training_data.cpp)
target_include_directories(kt_trainer_data PUBLIC trainer)
find_package(yaml-cpp REQUIRED)  # the configurations (config/train/*.yaml)
target_link_libraries(kt_trainer_data PUBLIC kt_inverse_hdf5 kt_cosserat_sim::kt_limb_file kt_inverse_runtime
                      PRIVATE yaml-cpp)
# kt_inverse_package_files: the package's figure scripts and files as its tools find them, installed or in the
# source folder (tools/figure_script.hpp).
add_library(kt_inverse_package_files STATIC tools/figure_script.cpp)
target_include_directories(kt_inverse_package_files PUBLIC tools)
target_compile_definitions(kt_inverse_package_files PRIVATE
                           KT_INVERSE_SCRIPTS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/scripts")
# Its loss-history figure (Fig. 4) is drawn by scripts/kt_plot_loss_history (matplotlib).
add_library(kt_trainer STATIC trainer/torch_models.cpp trainer/tension_loss.cpp trainer/train.cpp)
target_link_libraries(kt_trainer PUBLIC kt_trainer_data kt_inverse_runtime kt_inverse_package_files kt_common::kt_common
                      ${TORCH_LIBRARIES})
add_executable(kt_train trainer/kt_train.cpp)
target_compile_definitions(kt_train PRIVATE KT_TRAIN_CONFIG_DIR="${CMAKE_CURRENT_SOURCE_DIR}/config/train")
target_link_libraries(kt_train kt_trainer)
install(TARGETS kt_train RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY config/ DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION}/config)
if(CATKIN_ENABLE_TESTING)
  # test_train: trains ci_small on a small kt_dataset file, resume, export/readWeights, runtime = libtorch.
  kt_add_gtest(test_train test/test_train.cpp LIBRARIES kt_trainer TOOLS kt_train kt_cosserat_sim/kt_dataset
               DEFINITIONS KT_TRAIN_CONFIG_DIR="${CMAKE_CURRENT_SOURCE_DIR}/config/train")
  # test_train_parity: the Eigen runtime equals the trainer's libtorch forward of the same weights (1e-5 relative).
  kt_add_gtest(test_train_parity test/test_train_parity.cpp LIBRARIES kt_trainer)
endif()

# ---- tools (Eigen runtime + the simulator; no libtorch) ----
# kt_ik (the inverse-kinematics filter, contract in tools/ik_cli.hpp) and kt_evaluate (Tables II-III, runtimes,
# Fig. 5). They reuse kt_cosserat_sim's command-line pieces (simulator flags, the dataset reader).
add_library(kt_ik_tools STATIC tools/ik_rollout.cpp tools/ik_cli.cpp tools/evaluation.cpp)
target_include_directories(kt_ik_tools PUBLIC tools)
target_link_libraries(kt_ik_tools PUBLIC kt_inverse_runtime kt_inverse_refiner kt_inverse_default_model
                      kt_cosserat_sim::kt_cli_tools kt_common::kt_common)
add_executable(kt_ik tools/kt_ik.cpp)
target_link_libraries(kt_ik kt_ik_tools)
# Its Fig. 5 is drawn by scripts/kt_plot_tip_scatter (matplotlib), found beside the executable when installed, else
# in the source scripts/ (devel space).
add_executable(kt_evaluate tools/kt_evaluate.cpp)
target_link_libraries(kt_evaluate kt_ik_tools kt_inverse_hdf5 kt_inverse_package_files)
# scripts/kt_plot_csv (matplotlib): a line chart of two columns of a CSV file (the hysteresis figure of
# kt_cosserat_sim's limb_model.md). The three import scripts/figure_tool.py from their own folder: installed beside them.
install(PROGRAMS scripts/kt_plot_tip_scatter scripts/kt_plot_loss_history scripts/kt_plot_csv
        DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
# scripts/kt_tension_histories: tension histories (walks, jumps, pulls from rest) for kt_forward to turn into goals
# made by another history (models/README.md, the maneuver experience).
install(PROGRAMS scripts/kt_tension_histories DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(FILES scripts/figure_tool.py DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
# kt_weights_info: a weights file's version, kind, configuration, parameters, CRC and metadata (the limb it was
# trained for); --set-limb stamps a file with a limb file's limb (docs/kt_weights_format.md).
add_executable(kt_weights_info tools/kt_weights_info.cpp)
target_link_libraries(kt_weights_info kt_inverse_runtime kt_cosserat_sim::kt_limb_file kt_common::kt_common)
install(TARGETS kt_ik kt_evaluate kt_weights_info RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY models/ DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION}/models)
if(CATKIN_ENABLE_TESTING)
  # The kt_ik contract on streams and as a process (random weights; the shipped models load and run).
  kt_add_gtest(test_kt_ik test/test_kt_ik.cpp LIBRARIES kt_ik_tools TOOLS kt_ik)
  # kt_weights_info as a process (the report, --set-limb and its refusals); the shipped models carry
  # kt_cosserat_sim's shipped limb (kt_cosserat_sim_LIMB_YAML, its config/limb.yaml, from its find_package) and the
  # tensors of the version 1 files they were stamped from.
  kt_add_gtest(test_kt_weights_info test/test_weights_info.cpp LIBRARIES kt_inverse_runtime kt_cosserat_sim::kt_limb_file
               kt_common::kt_common
               DEFINITIONS KT_LIMB_YAML="${kt_cosserat_sim_LIMB_YAML}"
               KT_INVERSE_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/test/data" TOOLS kt_weights_info)
  # The evaluation's statistics and closed loop on a small dataset, kt_evaluate's outputs.
  kt_add_gtest(test_kt_evaluate test/test_evaluation.cpp LIBRARIES kt_ik_tools kt_inverse_hdf5
               TOOLS kt_evaluate kt_cosserat_sim/kt_dataset)
endif()

# ---- the pipeline (docs/pipeline.md) ----
# kt_make_model (Python, no ROS graph): limb file -> kt_dataset -> kt_train -> kt_evaluate -> an installed model
# folder (bringup.launch model_dir:=DIR), resumable.
# rosrun finds the source script in the devel space: a catkin_install_python relay beside it would make rosrun ask
# which of the two (it cannot tell the relay here, the workspace root being a package); /usr/bin/python3 already.
install(PROGRAMS scripts/kt_make_model DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
if(CATKIN_ENABLE_TESTING)
  # End to end on a tiny configuration: the installed folder, resume after --epochs-this-run / SIGINT / SIGTERM
  # (the dataset kept), changed inputs refused unless --force, bad arguments (Python unittest).
  kt_add_pyunit(test/test_kt_make_model.py)
  # kt_plot_tip_scatter: the PNG it draws from a tip scatter CSV, its refusals (bad CSV, existing output).
  kt_add_pyunit(test/test_kt_plot_tip_scatter.py)
  # kt_plot_loss_history: the PNG it draws from a loss history CSV, its refusals (bad CSV, existing output).
  kt_add_pyunit(test/test_kt_plot_loss_history.py)
  # kt_plot_csv: its CSV reading and series, the PNG of the requested size, its refusals (bad CSV or arguments,
  # existing output, links, FIFOs, devices, the input).
  kt_add_pyunit(test/test_kt_plot_csv.py)
  # kt_tension_histories: the same lines for a seed, walks within the box, pulled sets after a release, refusals.
  kt_add_pyunit(test/test_kt_tension_histories.py)
  # models/maneuvers_mu02.csv is what its recipe makes with today's planner (the recipe's first goals, its first rows).
  kt_add_pyunit(test/test_shipped_experience.py)
endif()

# ---- ROS node ----
# kt_inverse_node: a thin ROS adapter (src/node/inverse_node.cpp) over kt_inverse_runtime, no libtorch. The
# execution logic (goal queue, steps, tolerance) is ROS-free in kt_inverse_executor and unit-tested without a
# master; parameters and markers are in kt_inverse_node_adapter; the node itself is tested by rostest
# (test/ros/*.test, with). kt_inverse_latency measures goal -> command latency of a running node.
add_library(kt_inverse_executor STATIC src/node/waypoint_executor.cpp)
target_include_directories(kt_inverse_executor PUBLIC src/node)
target_link_libraries(kt_inverse_executor PUBLIC kt_inverse_runtime)
# kt_inverse_closed_loop: the node's refined inverse kinematics with closed-loop correction (closed_loop_ik.hpp:
# the learned guess refined by TipRefiner, then ClosedLoopCorrector's steps from the measured tip); ROS-free.
add_library(kt_inverse_closed_loop STATIC src/node/closed_loop_corrector.cpp src/node/closed_loop_ik.cpp
            src/node/model_adaptation.cpp)
target_include_directories(kt_inverse_closed_loop PUBLIC src/node)
# model_adaptation.cpp refits the IK model with kt_cosserat_sim's calibration (Ceres).
target_link_libraries(kt_inverse_closed_loop PUBLIC kt_inverse_runtime kt_inverse_refiner
                      PRIVATE kt_cosserat_sim::kt_calibration)
add_library(kt_inverse_node_adapter STATIC src/node/inverse_node_parameters.cpp src/node/ik_markers.cpp
            src/node/ik_result.cpp src/node/reach_tip_action.cpp src/node/live_inverse_model.cpp src/node/inverse_node_live_settings.cpp)
# kt_inverse_model_limb: the model file's limb against the IK model (model_limb_check.hpp); ROS-free.
add_library(kt_inverse_model_limb STATIC src/node/model_limb_check.cpp)
target_include_directories(kt_inverse_model_limb PUBLIC src/node)
target_link_libraries(kt_inverse_model_limb PUBLIC kt_inverse_runtime kt_cosserat_sim::kt_limb_file)
target_include_directories(kt_inverse_node_adapter PUBLIC ${catkin_INCLUDE_DIRS})
target_link_libraries(kt_inverse_node_adapter PUBLIC kt_inverse_executor kt_inverse_closed_loop kt_inverse_model_limb
                      kt_inverse_default_model kt_cosserat_sim::kt_limb_sim_adapter ${catkin_LIBRARIES})
add_dependencies(kt_inverse_node_adapter ${catkin_EXPORTED_TARGETS})
# kt/solve_tip: the IK query on the node's IK model, ROS-free (solve_tip_service.hpp), and its ROS side without a
# master (solve_tip_adapter.hpp: the solver of the node's parameters, the kt_msgs/SolveTip conversions).
add_library(kt_inverse_solve_tip STATIC src/node/solve_tip_service.cpp)
target_include_directories(kt_inverse_solve_tip PUBLIC src/node)
target_link_libraries(kt_inverse_solve_tip PUBLIC kt_inverse_executor kt_inverse_refiner kt_cosserat_sim::kt_limb_file)
add_library(kt_inverse_solve_tip_adapter STATIC src/node/solve_tip_adapter.cpp)
target_link_libraries(kt_inverse_solve_tip_adapter PUBLIC kt_inverse_solve_tip kt_inverse_node_adapter)
add_dependencies(kt_inverse_solve_tip_adapter ${catkin_EXPORTED_TARGETS})
# kt_inverse_node_core: the node's ROS side (inverse_node.hpp), shared by the executable and the nodelet.
add_library(kt_inverse_node_core STATIC src/node/inverse_node.cpp src/node/inverse_node_reconfigure.cpp
            src/node/reach_tip_server.cpp)
add_dependencies(kt_inverse_node_core ${PROJECT_NAME}_gencfg)
target_link_libraries(kt_inverse_node_core PUBLIC kt_inverse_node_adapter)
target_link_libraries(kt_inverse_node_core PUBLIC kt_inverse_solve_tip_adapter)
add_executable(kt_inverse_node src/node/inverse_node_main.cpp)
target_link_libraries(kt_inverse_node kt_inverse_node_core)
add_library(kt_inverse_latency_probe STATIC src/node/latency_probe.cpp)
target_include_directories(kt_inverse_latency_probe PUBLIC src/node ${catkin_INCLUDE_DIRS})
target_link_libraries(kt_inverse_latency_probe PUBLIC ${catkin_LIBRARIES} PRIVATE kt_common::kt_common)
add_dependencies(kt_inverse_latency_probe ${catkin_EXPORTED_TARGETS})
add_executable(kt_inverse_latency src/node/latency_tool.cpp)
target_link_libraries(kt_inverse_latency kt_inverse_latency_probe)
# kt_reach: one ReachTip goal from the command line (src/node/reach_tip_client.cpp, inverse_node.md).
add_executable(kt_reach src/node/reach_tip_client.cpp)
target_include_directories(kt_reach PRIVATE ${catkin_INCLUDE_DIRS})
target_link_libraries(kt_reach kt_common::kt_common ${catkin_LIBRARIES})
add_dependencies(kt_reach ${catkin_EXPORTED_TARGETS})
install(TARGETS kt_inverse_node kt_inverse_latency kt_reach RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
# kt_inverse_nodelets (nodelet_plugins.xml): kt_inverse/InverseNodelet, the node in a nodelet manager
# (kt_bringup/launch/bringup_nodelet.launch), and kt_inverse/LatencyNodelet, kt_inverse_latency inside it.
# Found here, not as catkin components: only the nodelet library builds with them.
find_package(nodelet REQUIRED)  # libnodeletlib-dev (its pluginlib, pluginlib-dev, with it)
add_library(kt_inverse_nodelets SHARED src/node/inverse_nodelet.cpp src/node/latency_nodelet.cpp)
target_include_directories(kt_inverse_nodelets PRIVATE ${nodelet_INCLUDE_DIRS})
target_link_libraries(kt_inverse_nodelets kt_inverse_node_core kt_inverse_latency_probe ${nodelet_LIBRARIES})
install(TARGETS kt_inverse_nodelets LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
install(FILES nodelet_plugins.xml DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
# launch/inverse_node.launch: the node with config/inverse_node.yaml (kt_bringup's bringup.launch includes it).
install(DIRECTORY launch DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  find_package(roslaunch REQUIRED)
  # launch/inverse_node.launch parses and names existing packages, nodes and files.
  roslaunch_add_file_check(launch)
  # No master: the bounded newest-wins queue, the sequence-gap count, the executor's steps/tolerance/queue over
  # small random models, the goal range, the parameters' validation, the markers and the model limb check.
  kt_add_gtest(test_kt_inverse_node_units test/test_goal_queue.cpp test/test_sequence_gaps.cpp
               test/test_waypoint_executor.cpp test/ros/test_node_units.cpp test/test_model_limb_check.cpp
               LIBRARIES kt_inverse_node_adapter)
  # No master: the live parameters (dynamic_reconfigure): a requested set accepted or refused (the node's validation),
  # the inverse model's settings replaced between waypoints (learned model and friction state kept), the executor's
  # steps and tolerance.
  kt_add_gtest(test_kt_inverse_live_parameters test/test_live_parameters.cpp LIBRARIES kt_inverse_node_adapter)
  # No master: the corrector on synthetic plants; ClosedLoopIk against simulated limbs equal to the IK model and
  # with Young's modulus x1.2 / x0.8 (reached within 0.5 mm in 5 corrections), unreachable goals, bad input.
  kt_add_gtest(test_kt_inverse_closed_loop test/test_closed_loop_corrector.cpp test/test_closed_loop_ik.cpp
               test/test_model_adaptation.cpp LIBRARIES kt_inverse_closed_loop)
  # The closed loop on hysteretic limbs, measured (inverse_node.md, "Tendon friction"):
  #   devel/lib/kt_inverse/kt_inverse_closed_loop_bench --limb stiff|mu03 --goals 40 [--experience 1]
  add_executable(kt_inverse_closed_loop_bench EXCLUDE_FROM_ALL test/bench_closed_loop_friction.cpp)
  target_link_libraries(kt_inverse_closed_loop_bench kt_inverse_closed_loop kt_inverse_default_model kt_common::kt_common)
  set_target_properties(kt_inverse_closed_loop_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY
                        ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_BIN_DESTINATION})
  # No master: the status and reason of kt/ik_result (makeIkResult), the exact-IK parameters' validation.
  kt_add_gtest(test_kt_inverse_ik_result test/test_ik_result.cpp LIBRARIES kt_inverse_node_adapter)
  # No master: kt/solve_tip's query (reached goals on the model, unreachable ones' nearest tip, rejections, the seed
  # under friction, the timeout) and its kt_msgs/SolveTip response.
  kt_add_gtest(test_kt_inverse_solve_tip test/test_solve_tip.cpp LIBRARIES kt_inverse_solve_tip_adapter)
  # The node under rostest with the simulated limb: reaching goals (limb_base, world, limb_tip), rejections, an
  # absurd goal, paths (whole, an overlong one refused), reset, a goal flood and its accounting, the limb state's
  # rate (hztest), no limb state yet, limb_sim_node killed and respawned (bringup.launch respawn:=true); the node's
  # start-up (bad model files and parameter types, SIGINT) with the node as the test's child process.
  # The test nodes share kt_cosserat_sim's rostest support (kt_cosserat_sim/testing/rostest_support.hpp). The nodes
  # of kt_cosserat_sim they launch (limb_sim_node) come from the normal build of the workspace.
  # The start-up tests run the node binary themselves (inverse_node_start_up.test).
  kt_add_rostest_node(test_inverse_node test/ros/test_inverse_node.cpp LIBRARIES kt_inverse_runtime
                      TOOLS kt_inverse_node)
  foreach(test_file inverse_node inverse_node_default_variant inverse_node_flood inverse_node_no_state
                    inverse_node_restart inverse_node_model_failure inverse_node_start_up)
    add_rostest(test/ros/${test_file}.test DEPENDENCIES kt_inverse_node test_inverse_node)
  endforeach()
  # Exact IK under rostest: closed-loop correction on limbs with Young's modulus x1.2 / x0.8 (0.5 mm in 5
  # corrections), kt/ik_result, an unreachable goal (diagnostics WARN, nearest-reachable marker), a NaN goal.
  kt_add_rostest_node(test_ik_result test/ros/test_ik_result.cpp LIBRARIES kt_cosserat_sim::kt_cosserat_model)
  # Live parameters (dynamic_reconfigure's Python client, test/ros/test_inverse_node_live_parameters.py): the server
  # starts from the loaded values; steps_per_waypoint 1 -> 3 seen in kt/ik_result.steps, /diagnostics and rosparam;
  # a pretension above max_tension refused and logged; refine switched off and on.
  add_rostest(test/ros/inverse_node_live_parameters.test DEPENDENCIES kt_inverse_node)
  # The model trained for another limb than the IK model's: the "model limb" WARN, goals still reached.
  # Hysteretic limbs (tendon friction 0.2 with E x1.2; 0.3): goals of other histories, approach maneuvers, the refit.
  # A limb with tendon friction and no model: the shipped model trained for it (model_file on /diagnostics).
  foreach(test_file inverse_node_mismatch_stiff inverse_node_mismatch_soft inverse_node_ik_result
                    inverse_node_model_limb inverse_node_friction_stiff inverse_node_friction_mu03
                    inverse_node_friction_default)
    add_rostest(test/ros/${test_file}.test DEPENDENCIES kt_inverse_node test_ik_result)
  endforeach()
  # kt/solve_tip under rostest: answers on the IK model, rejections, the timeout; the limb never moves.
  kt_add_rostest_node(test_solve_tip test/ros/test_solve_tip.cpp LIBRARIES kt_cosserat_sim::kt_cosserat_model)
  add_rostest(test/ros/inverse_node_solve_tip.test DEPENDENCIES kt_inverse_node test_solve_tip)
  # The ReachTip action (kt/reach_tip): reached with feedback, unreachable, preempted (a newer goal, kt/goal),
  # cancelled, refused goals, a goal's own redundancy, goals before the first limb state; kt_reach's exit status.
  kt_add_rostest_node(test_reach_tip test/ros/test_reach_tip.cpp LIBRARIES kt_cosserat_sim::kt_cosserat_model
                      TOOLS kt_reach)
  foreach(test_file reach_tip reach_tip_no_state)
    add_rostest(test/ros/${test_file}.test DEPENDENCIES kt_inverse_node test_reach_tip kt_reach)
  endforeach()
endif()

# ---- benchmarks ----
# kt_inverse_bench (Google Benchmark): BM_KtWindowStep, BM_KtStreamStep, BM_FfnnPredict at batch 1, one thread, and
# BM_RefineGoal (TipRefiner per goal, warm-started from the shipped KT-stream model):
#   devel/lib/kt_inverse/kt_inverse_bench
find_package(benchmark QUIET)
if(benchmark_FOUND)
  add_executable(kt_inverse_bench bench/kt_inverse_bench.cpp)
  target_link_libraries(kt_inverse_bench kt_inverse_runtime kt_inverse_refiner kt_inverse_default_model
                        kt_common::kt_common benchmark::benchmark)
else()
  message(STATUS "kt_inverse: Google Benchmark (libbenchmark-dev) not found, kt_inverse_bench not built")
endif()
# kt_warm_start_bench: kt_ik's loop on goal files with the guess from a model or none, solves and time per goal
# (docs/models_and_evaluation.md, "Warm starts"); built on request: --target kt_warm_start_bench
add_executable(kt_warm_start_bench EXCLUDE_FROM_ALL bench/warm_start_bench.cpp)
target_link_libraries(kt_warm_start_bench kt_ik_tools)

# ---- tests ----
if(CATKIN_ENABLE_TESTING)
  # The refiner: known tensions recovered, bounds, the redundancy objectives, unreachable goals against a brute-force
  # grid, bad input.
  kt_add_gtest(test_kt_inverse_refiner test/test_tip_refiner.cpp LIBRARIES kt_inverse_refiner)
  # Approach maneuvers under friction: goals of other histories reached, every answer replayed on an independent
  # solver carrying the friction state; maneuvers off and mu = 0 give TipRefiner's answers; the planner's experience
  # saved, read back and learned, refused for another limb, the reader's refusals.
  kt_add_gtest(test_kt_inverse_maneuver test/test_maneuver_planner.cpp test/test_maneuver_experience.cpp
               LIBRARIES kt_inverse_refiner)
  # The default model for a limb: frictionless -> the variant's paper model without reading a file, friction -> the
  # shipped model trained for it (exact or nearest), over a folder of small stamped models and the package's own.
  kt_add_gtest(test_kt_inverse_default_model test/test_default_model.cpp LIBRARIES kt_inverse_default_model)
  # The container: round trip with metadata, version 1 files (test/data/weights_v1_ffnn_tiny.ktw), every bound of
  # the configuration and the metadata, hostile sizes, non-regular files.
  kt_add_gtest(test_kt_inverse_weights test/test_weights_file.cpp LIBRARIES kt_inverse_runtime
               DEFINITIONS KT_INVERSE_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/test/data")
  # Token assembly and masking, causality, window KV cache / sliding recompute and stream rolling cache against
  # full recomputes, FFNN, loader errors.
  kt_add_gtest(test_kt_inverse_runtime test/test_gpt_runtime.cpp LIBRARIES kt_inverse_runtime)
  # No heap allocation in step()/predict(): its own executable, it replaces malloc with a counting wrapper.
  kt_add_gtest(test_kt_inverse_no_allocation test/test_no_allocation.cpp LIBRARIES kt_inverse_runtime)
endif()

kt_install_package_libraries(kt_inverse_runtime kt_inverse_refiner)

# ---- fuzz runs (sanitizer build only: tools/sanitize.sh, docs/sanitizers_and_fuzzing.md) ----
if(KT_SANITIZE AND CATKIN_ENABLE_TESTING)
  kt_add_fuzz_target(weights_file 30000 LIBRARIES kt_inverse_runtime)
  kt_add_fuzz_target(maneuver_experience 20000 LIBRARIES kt_inverse_refiner)
  kt_add_fuzz_target(tool_lines 200000 LIBRARIES kt_ik_tools)
  kt_add_fuzz_target(tool_flags 200000 LIBRARIES kt_ik_tools)
endif()

# Root of the Kinematics Transformer soft-limb workspace. It is two things at once:
#
#  1. The top-level CMake project of a self-contained catkin workspace (the README way, what tools/build.sh does):
#       cmake -S <repo> -B <repo>/build -DCATKIN_DEVEL_PREFIX=<repo>/devel -DPYTHON_EXECUTABLE=/usr/bin/python3
#     catkin_make cannot be used for this: it refuses a workspace root that holds a package.xml/CMakeLists.txt
#     beside src/, so this file does by hand what catkin's toplevel.cmake does.
#
#  2. The catkin package `kt_soft_limb`, found by someone else's catkin_make when this repo is cloned into their
#     workspace as ws/src/<repo>. Their catkin stops descending at our package.xml, so it only sees this package and
#     add_subdirectory()s this file; we then add the packages under src/ ourselves.
#
# Either way, src/CMakeLists.txt calls catkin_workspace(), which orders the packages under src/ topologically (it
# searches CMAKE_CURRENT_SOURCE_DIR, i.e. src/) and add_subdirectory()s each; then this package declares itself and
# registers the workspace-level tests of test/.
cmake_minimum_required(VERSION 3.16)
project(kt_soft_limb)

if(CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
  # Case 1: we are the workspace. Same steps as /usr/share/catkin/cmake/toplevel.cmake: with CATKIN_TOPLEVEL set,
  # catkinConfig.cmake includes catkin's all.cmake (devel space, setup.bash, test targets) only while
  # CATKIN_TOPLEVEL_FIND_PACKAGE is set, here in this top scope, so every package below shares one catkin set-up.
  set(CATKIN_TOPLEVEL TRUE)
  set(catkin_search_path "")
  if(NOT DEFINED CMAKE_PREFIX_PATH AND NOT "$ENV{CMAKE_PREFIX_PATH}" STREQUAL "")
    string(REPLACE ":" ";" CMAKE_PREFIX_PATH "$ENV{CMAKE_PREFIX_PATH}")
  endif()
  foreach(path ${CMAKE_PREFIX_PATH})
    if(EXISTS "${path}/.catkin")
      list(APPEND catkin_search_path "${path}")
    endif()
  endforeach()
  set(CATKIN_TOPLEVEL_FIND_PACKAGE TRUE)
  find_package(catkin QUIET NO_POLICY_SCOPE PATHS ${catkin_search_path})
  unset(CATKIN_TOPLEVEL_FIND_PACKAGE)
  if(NOT catkin_FOUND)
    message(FATAL_ERROR "find_package(catkin) failed: install the Debian packages of tools/debian-packages.txt "
                        "(bash tools/setup.sh)")
  endif()
endif()
# Case 2 needs nothing here: the outer workspace's toplevel.cmake has already set catkin up.

# -DKT_NATIVE=ON: every package for this CPU (-march=native: the Eigen runtime's AVX2/FMA code paths, faster, not
# portable). All or nothing: translation units built for AVX and for SSE2 disagree on Eigen's alignment of
# fixed-size types (e.g. Vector4d) and of its heap blocks, so mixing them corrupts data passed between packages.
option(KT_NATIVE "build every package with -march=native (this CPU only)" OFF)
if(KT_NATIVE)
  add_compile_options(-march=native)
endif()

# -DKT_SANITIZE=ON: every package with AddressSanitizer + UndefinedBehaviorSanitizer, any finding fatal, and the
# packages' fuzz runs (kt_add_fuzz_target, each package's test/fuzz/). tools/sanitize.sh configures such a build in
# build-asan/ (build type "Sanitize", whose only optimisation is the -O1 here) and runs the ROS-free libraries' gtests
# and the fuzz runs in it. GCC's -fsanitize=undefined leaves out float-cast-overflow (a double out of an integer's
# range cast to it): added.
option(KT_SANITIZE "build with -fsanitize=address,undefined and the fuzz drivers (tools/sanitize.sh)" OFF)
if(KT_SANITIZE)
  set(kt_sanitizers -fsanitize=address,undefined,float-cast-overflow)
  add_compile_options(-O1 -g -fno-omit-frame-pointer ${kt_sanitizers} -fno-sanitize-recover=all)
  add_link_options(${kt_sanitizers})
endif()

# The packages of src/ (kt_msgs, kt_cosserat_sim, kt_bringup, ...), in dependency order.
add_subdirectory(src)

# ---- the kt_soft_limb package itself: workspace-level integration tests ----
find_package(catkin REQUIRED COMPONENTS kt_common)  # kt_common: kt_add_pyunit

# rospack stops descending at the first package.xml, so with ROS_PACKAGE_PATH=<repo> (what catkin's devel space
# sets) it would only see kt_soft_limb. This hook puts <repo>/src in front of ROS_PACKAGE_PATH so that rospack,
# rosrun and roslaunch find kt_msgs, kt_cosserat_sim and kt_bringup after `source devel/setup.bash`.
catkin_add_env_hooks(50.kt_soft_limb_package_path SHELLS sh DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/cmake/env-hooks)

catkin_package()

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)

  # Python unittests (stdlib + rosunit, no ROS graph): checks of the workspace scripts themselves.
  kt_add_pyunit(test/test_workspace_scripts.py)
  # kt_make_model's folder in bringup.launch model_dir:= (the parameters, then the node on a master of its own).
  kt_add_pyunit(test/test_model_dir.py)
  # The shell blocks of README.md's tour and docs/your_own_limb.md run as pasted, with the output lines they mark
  # (tools/run_doc_blocks.py; masters of their own on free ports), and the runner fails on broken documents.
  kt_add_pyunit(test/test_doc_walkthroughs.py)

  # Workspace-level rostests (test/*.test: launch the nodes of several packages together).
  # Register each file here, with DEPENDENCIES on the executables it launches, e.g.
  #   add_rostest(test/limb_sim.test DEPENDENCIES limb_sim_node)
endif()

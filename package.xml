<?xml version="1.0"?>
<package format="3">
  <name>kt_soft_limb</name>
  <version>0.1.0</version>
  <description>
    Kinematics Transformer soft-limb workspace: builds the packages under src/ (kt_msgs, kt_cosserat_sim,
    kt_bringup) and holds the workspace-level integration tests (test/). See README.md.
  </description>
  <maintainer email="dev@kt.local">KT developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <!-- The packages under src/ are built by this package's CMakeLists.txt (add_subdirectory(src)), before this
       package declares itself: kt_common for its CMake helpers (kt_add_pyunit), the others for what the tests of
       test/ run. -->
  <build_depend>kt_common</build_depend>
  <test_depend>rostest</test_depend>
  <test_depend>rosunit</test_depend>
  <test_depend>kt_msgs</test_depend>
  <test_depend>kt_cosserat_sim</test_depend>
  <test_depend>kt_bringup</test_depend>
</package>

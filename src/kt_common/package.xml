<?xml version="1.0"?>
<package format="3">
  <name>kt_common</name>
  <version>0.1.0</version>
  <description>
    The ROS-free utilities every package of the Kinematics Transformer stack uses: strict number parsing, the
    command-line parser's shared pieces, the output-file rules, the CSV reader, the PNG image; helpers for the tests
    of the command-line tools; and the CMake helpers of the workspace's packages (their compile settings and test
    registration).
  </description>
  <maintainer email="dev@kt.local">KT developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <!-- png_image.cpp writes and reads PNG files with libpng -->
  <depend>libpng-dev</depend>
  <!-- CLI11, header-only, inside the command-line parser (src/cli.cpp) only -->
  <build_depend>libcli11-dev</build_depend>
  <test_depend>gtest</test_depend>
  <test_depend>rosunit</test_depend>
</package>

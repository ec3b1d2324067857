<?xml version="1.0"?>
<package format="3">
  <name>kt_msgs</name>
  <version>0.1.0</version>
  <description>Messages of the Kinematics Transformer soft-limb stack: tendon forces, limb state, the inverse kinematics' result per waypoint, the ReachTip action and the SolveTip service.</description>
  <maintainer email="dev@kt.local">KT developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <depend>std_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>actionlib_msgs</depend>
  <exec_depend>message_runtime</exec_depend>
</package>

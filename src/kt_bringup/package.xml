<?xml version="1.0"?>
<package format="3">
  <name>kt_bringup</name>
  <version>0.1.0</version>
  <description>
    Bring-up of the simulated soft limb (its URDF, limb file and limb_sim.launch are kt_cosserat_sim's, the inverse
    node's parameters and inverse_node.launch kt_inverse's): bringup.launch (the limb and kt_inverse_node), the
    inverse-kinematics demo (demo.launch), recording and replaying sessions (record.launch, replay.launch) and the
    tendon demo (tendon_demo.launch); waypoint_player (goal trajectories), tracking_report_node and kt_bag_report
    (tracking error live and from a bag), and tendon_sequence_player, which drives the limb through a scripted tendon
    sequence and records the tip per step.
  </description>
  <maintainer email="dev@kt.local">KT developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <depend>roscpp</depend>
  <depend>kt_msgs</depend>
  <!-- off-screen marker rendering: marker_snapshot_node (OSMesa), config/limb.rviz and launch/rviz.launch -->
  <depend>visualization_msgs</depend>
  <depend>std_srvs</depend>
  <depend>kt_common</depend>
  <!-- the renderer's camera maths -->
  <build_depend>eigen</build_depend>
  <depend>kt_inverse</depend>
  <depend>libosmesa6-dev</depend>
  <exec_depend>rviz</exec_depend>
  <!-- waypoints, record/replay: waypoint_player (kt_cosserat_model), kt_bag_report (rosbag) -->
  <depend>geometry_msgs</depend>
  <depend>rosbag</depend>
  <depend>kt_cosserat_sim</depend>
  <!-- sensor inputs: limb_state_assembler (mocap PoseStamped + JointState/TendonForces -> LimbState) -->
  <depend>sensor_msgs</depend>
  <depend>diagnostic_msgs</depend>
  <depend>tf2_ros</depend>
  <depend>tf2_eigen</depend>
  <depend>message_filters</depend>
  <exec_depend>roslaunch</exec_depend>
  <!-- launch/bringup_nodelet.launch: the nodelet manager (its test calls the manager's services) -->
  <depend>nodelet</depend>
  <test_depend>rostest</test_depend>
  <test_depend>roslaunch</test_depend>
  <test_depend>gtest</test_depend>
  <!-- test_offscreen_renderer draws solved rods (kt_cosserat_model); test_rviz_smoke needs xvfb-run (Debian package
       xvfb, no rosdep key: the test skips itself without it) -->
</package>

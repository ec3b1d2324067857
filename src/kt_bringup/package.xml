<?xml version="1.0"?>
<package format="3">
  <name>kt_bringup</name>
  <version>0.1.0</version>
  <description>
    Bring-up of the simulated soft limb: its URDF (mount and nominal shape), its parameters (config/limb.yaml),
    launch files for the simulator (limb_sim.launch) and the main demo (demo.launch), and tendon_sequence_player,
    which drives the limb through a scripted tendon sequence and records the tip per step.
  </description>
  <maintainer email="dev@kt.local">KT developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <depend>roscpp</depend>
  <depend>kt_msgs</depend>
  <exec_depend>kt_cosserat_sim</exec_depend>
  <exec_depend>roslaunch</exec_depend>
  <test_depend>rostest</test_depend>
  <test_depend>roslaunch</test_depend>
  <test_depend>gtest</test_depend>
</package>

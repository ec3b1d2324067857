<?xml version="1.0"?>
<package format="3">
  <name>kt_cosserat_sim</name>
  <version>0.1.0</version>
  <description>
    Steady-state Cosserat model of the tapered four-tendon silicone limb: a ROS-free C++/Eigen library, the
    kt_forward and kt_dataset command-line tools, and the simulated-limb node. The shipped limb: its limb file
    (config/limb.yaml), its URDF (urdf/limb.urdf: mount and nominal shape), the node's own parameters
    (config/limb_sim.yaml) and launch/limb_sim.launch, which starts the node with them.
  </description>
  <maintainer email="dev@kt.local">KT developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>eigen</build_depend>
  <build_export_depend>eigen</build_export_depend>
  <depend>roscpp</depend>
  <depend>kt_common</depend>
  <depend>kt_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>tf2_ros</depend>
  <depend>tf2_msgs</depend>
  <!-- kt/tendon_states (JointState), the load-cell-like output of the real-limb path -->
  <depend>sensor_msgs</depend>
  <depend>urdfdom</depend>
  <depend>hdf5</depend>
  <!-- the limb file (limb_file.hpp): rosdep key yaml-cpp, Debian libyaml-cpp-dev -->
  <depend>yaml-cpp</depend>
  <!-- kt_calibrate: Ceres Solver (rosdep key libceres-dev, Debian libceres-dev) and its bag input -->
  <depend>libceres-dev</depend>
  <depend>rosbag</depend>
  <depend>roslz4</depend>
  <depend>bzip2</depend>
  <!-- the nodelets (nodelet_plugins.xml); rospack finds their plugin file through the dependency on nodelet -->
  <depend>nodelet</depend>
  <depend>pluginlib</depend>
  <!-- the live parameters (cfg/LimbSim.cfg) and their /diagnostics status -->
  <depend>dynamic_reconfigure</depend>
  <depend>diagnostic_msgs</depend>
  <!-- launch/limb_sim.launch (scripts/limb_urdf.py writes its robot_description); test_limb_yaml reads YAML -->
  <exec_depend>roslaunch</exec_depend>
  <exec_depend>python3</exec_depend>
  <test_depend>rostest</test_depend>
  <test_depend>roslaunch</test_depend>
  <test_depend>gtest</test_depend>
  <test_depend>python3-yaml</test_depend>
  <export>
    <nodelet plugin="${prefix}/nodelet_plugins.xml"/>
  </export>
</package>

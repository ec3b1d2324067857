<?xml version="1.0"?>
<package format="3">
  <name>kt_inverse</name>
  <version>0.1.0</version>
  <description>
    Inverse kinematics of the tendon-driven limb by learning: the Kinematics Transformer (minGPT-style decoder, the
    paper's windowed model and the KT-stream variant) and the FFNN baseline. A ROS-free Eigen runtime and the
    versioned weights file it reads; the libtorch trainer kt_train.
  </description>
  <maintainer email="dev@kt.local">KT developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>eigen</build_depend>
  <build_export_depend>eigen</build_export_depend>
  <!-- kt_train only: the dataset file (libhdf5's C++ API) and libtorch (Debian's libtorch-dev) -->
  <build_depend>hdf5</build_depend>
  <build_depend>libtorch-dev</build_depend>
  <!-- kt_train's configurations (config/train/*.yaml): rosdep key yaml-cpp, Debian libyaml-cpp-dev -->
  <build_depend>yaml-cpp</build_depend>
  <!-- the figure scripts (scripts/kt_plot_*) draw with matplotlib (Debian's python3-matplotlib) -->
  <exec_depend>python3-matplotlib</exec_depend>
  <!-- kt_inverse_node -->
  <depend>roscpp</depend>
  <depend>kt_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>diagnostic_msgs</depend>
  <depend>std_srvs</depend>
  <depend>tf2_ros</depend>
  <depend>tf2_geometry_msgs</depend>
  <!-- kt_inverse_node's ReachTip action server and kt_reach -->
  <depend>actionlib</depend>
  <!-- kt/tendon_command_joint_states -->
  <depend>sensor_msgs</depend>
  <!-- kt_inverse_refiner and the tools build on its model library; test_train runs its kt_dataset -->
  <depend>kt_common</depend>
  <depend>kt_cosserat_sim</depend>
  <!-- the nodelets (nodelet_plugins.xml); rospack finds their plugin file through the dependency on nodelet -->
  <depend>nodelet</depend>
  <depend>pluginlib</depend>
  <!-- the live parameters (cfg/InverseNode.cfg) -->
  <depend>dynamic_reconfigure</depend>
  <!-- launch/inverse_node.launch; its default IK model is kt_cosserat_sim's config/limb.yaml -->
  <exec_depend>roslaunch</exec_depend>
  <test_depend>rostest</test_depend>
  <test_depend>roslaunch</test_depend>
  <test_depend>gtest</test_depend>
  <export>
    <nodelet plugin="${prefix}/nodelet_plugins.xml"/>
  </export>
</package>

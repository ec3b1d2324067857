<?xml version="1.0"?>
<!-- Test description for the limb_sim_node rostests: a 0.5 m limb (not the default 0.6 m, so that the tests see the
     geometry/length parameter and the URDF reach the node) hanging from a mount at (0.1, -0.2, 1.5) m of world. -->
<robot name="kt_limb_test">
  <link name="world"/>
  <link name="limb_base"/>
  <link name="limb_tip"/>
  <joint name="limb_mount" type="fixed">
    <parent link="world"/>
    <child link="limb_base"/>
    <origin xyz="0.1 -0.2 1.5" rpy="0 1.5707963267948966 0"/>
  </joint>
  <joint name="limb_nominal_shape" type="floating">
    <parent link="limb_base"/>
    <child link="limb_tip"/>
    <origin xyz="0.5 0 0" rpy="0 0 0"/>
  </joint>
</robot>

<?xml version="1.0"?>
<!-- The simulated soft limb: its mount in the world and its nominal (straight, unloaded) shape.

     limb_sim_node reads this file from robot_description with urdfdom:
       * the joints from `world` to `limb_base` are the mount (all fixed); the node broadcasts the result as the static
         transform world -> limb_base;
       * the joint from `limb_base` to `limb_tip` gives the nominal shape: the tip on +x of limb_base at the limb's
         nominal length, which must equal the node's geometry/length parameter (config/limb.yaml) - the node refuses
         to start otherwise. The joint is `floating` because the tip moves: the node publishes the actual
         limb_base -> limb_tip on /tf from the solved shape. (Do not run robot_state_publisher on this description.)
       * the four prismatic joints below `limb_base` are the tendons: their names are the tendons' names in
         sensor_msgs/JointState (joint_states: effort = the applied tension, N; kt/tendon_command_joint_states: the
         commanded one). Tendon i is the joint whose origin lies at the limb file's geometry/tendon_angles[i] about +x
         of limb_base (from +y); the nodes refuse joints that do not match those angles one to one. A URDF without
         such joints names them tendon1..tendon4. Each joint's origin is where its tendon leaves the base section
         (geometry/tendon_offset_base from the axis), its axis -x: a positive position would be the tendon drawn out
         towards its actuator. No position is published (the excursion is not modelled); the limits only satisfy
         URDF (effort: max_tension; the excursion cannot exceed the limb's length). limb_sim_node broadcasts each
         tendon link as a static transform at the joint's origin, for rviz's RobotModel.

     Frames (REP-103, SI units): limb_base is at the centre of the base section; at rest the rod lies along +x of
     limb_base; tendon 1 is on +y, 2 on +z, 3 on -y, 4 on -z of limb_base. The mount hangs the limb: rpy = (0, pi/2, 0)
     turns +x of limb_base to -z of world (down), so gravity along +x of limb_base (config/limb.yaml) is the real
     gravity, and puts the base 1 m above the world origin. -->
<robot name="kt_soft_limb">
  <material name="mount_grey">
    <color rgba="0.45 0.45 0.5 1.0"/>
  </material>
  <material name="nominal_ghost">
    <color rgba="0.8 0.8 0.8 0.25"/>
  </material>

  <link name="world"/>

  <link name="limb_base">
    <!-- The mounting plate behind the base section. -->
    <visual name="mount_plate">
      <origin xyz="-0.005 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry>
        <cylinder radius="0.045" length="0.010"/>
      </geometry>
      <material name="mount_grey"/>
    </visual>
    <!-- The nominal shape as a faint cylinder of the mean radius (URDF has no cone; the shaded tapered rod that
         follows the tendons is on /kt/markers). -->
    <visual name="nominal_shape">
      <origin xyz="0.3 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry>
        <cylinder radius="0.020" length="0.6"/>
      </geometry>
      <material name="nominal_ghost"/>
    </visual>
  </link>

  <link name="limb_tip">
    <visual name="tip_disc">
      <origin xyz="0 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry>
        <cylinder radius="0.010" length="0.002"/>
      </geometry>
      <material name="mount_grey"/>
    </visual>
  </link>

  <!-- Tendons 1..4 (+y, +z, -y, -z of limb_base), where they leave the base section. -->
  <link name="tendon1_exit"/>
  <link name="tendon2_exit"/>
  <link name="tendon3_exit"/>
  <link name="tendon4_exit"/>

  <joint name="limb_mount" type="fixed">
    <parent link="world"/>
    <child link="limb_base"/>
    <origin xyz="0 0 1.0" rpy="0 1.5707963267948966 0"/>
  </joint>

  <joint name="limb_nominal_shape" type="floating">
    <parent link="limb_base"/>
    <child link="limb_tip"/>
    <origin xyz="0.6 0 0" rpy="0 0 0"/>
  </joint>

  <joint name="tendon1" type="prismatic">
    <parent link="limb_base"/>
    <child link="tendon1_exit"/>
    <origin xyz="0 0.02 0" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-0.6" upper="0.6" effort="10.0" velocity="1.0"/>
  </joint>
  <joint name="tendon2" type="prismatic">
    <parent link="limb_base"/>
    <child link="tendon2_exit"/>
    <origin xyz="0 0 0.02" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-0.6" upper="0.6" effort="10.0" velocity="1.0"/>
  </joint>
  <joint name="tendon3" type="prismatic">
    <parent link="limb_base"/>
    <child link="tendon3_exit"/>
    <origin xyz="0 -0.02 0" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-0.6" upper="0.6" effort="10.0" velocity="1.0"/>
  </joint>
  <joint name="tendon4" type="prismatic">
    <parent link="limb_base"/>
    <child link="tendon4_exit"/>
    <origin xyz="0 0 -0.02" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-0.6" upper="0.6" effort="10.0" velocity="1.0"/>
  </joint>
</robot>

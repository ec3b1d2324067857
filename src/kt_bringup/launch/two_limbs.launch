<!-- Two limbs side by side, each its own bringup.launch (simulated limb + inverse node) in a namespace of its own,
     left and right: their topics are /left/kt/... and /right/kt/..., their tf frames left/limb_base, left/limb_tip and
     right/limb_base, right/limb_tip under the one shared world frame, their diagnostics /left/kt_inverse_node: ... and
     /right/kt_inverse_node: ..., their URDFs /left/robot_description and /right/robot_description. Each limb's mount
     is the URDF's moved by left_xyz / right_xyz in world (0.8 m apart: the reaches, 0.27 m each, stay apart).
     use_rviz:=true shows both in one rviz (config/two_limbs.rviz); clicked_goals:=true relays each namespace's
     clicked_point to its kt/goal (rviz's Publish Point tool publishes left/clicked_point in two_limbs.rviz; set the
     tool's Topic to right/clicked_point for the other limb).
     Run: roslaunch kt_bringup two_limbs.launch [use_rviz:=true] [clicked_goals:=true]
          rostopic pub -1 /left/kt/goal geometry_msgs/PointStamped \
            '{header: {frame_id: left/limb_base}, point: {x: 0.212509, y: 0.070823, z: 0.177035}}' -->
<launch>
  <arg name="left_xyz" default="0 0.4 0" doc="m, the left limb's mount moved by this in world"/>
  <arg name="right_xyz" default="0 -0.4 0" doc="m, the right limb's mount moved by this in world"/>
  <arg name="variant" default="stream" doc="inverse model of both: window, stream or ffnn"/>
  <arg name="model" default="config" doc="bringup.launch's model of both: a shipped model's name or a weights file"/>
  <arg name="limb" default="$(find kt_cosserat_sim)/config/limb.yaml" doc="limb file of both limbs (IK model and simulated)"/>
  <arg name="left_sim_limb" default="$(arg limb)" doc="limb file of the simulated left limb"/>
  <arg name="right_sim_limb" default="$(arg limb)" doc="limb file of the simulated right limb"/>
  <arg name="steps_per_waypoint" default="1" doc="commands per goal at most (both)"/>
  <arg name="use_rviz" default="false" doc="one rviz showing both limbs (needs a display)"/>
  <arg name="clicked_goals" default="false" doc="each namespace's clicked_point becomes its kt/goal"/>

  <group ns="left">
    <include file="$(find kt_bringup)/launch/bringup.launch">
      <arg name="limb_name" value="left"/>
      <arg name="base_xyz" value="$(arg left_xyz)"/>
      <arg name="variant" value="$(arg variant)"/>
      <arg name="model" value="$(arg model)"/>
      <arg name="limb" value="$(arg limb)"/>
      <arg name="sim_limb" value="$(arg left_sim_limb)"/>
      <arg name="steps_per_waypoint" value="$(arg steps_per_waypoint)"/>
    </include>
    <include file="$(find kt_bringup)/launch/rviz.launch">
      <arg name="start_rviz" value="false"/>
      <arg name="clicked_goals" value="$(arg clicked_goals)"/>
    </include>
  </group>
  <group ns="right">
    <include file="$(find kt_bringup)/launch/bringup.launch">
      <arg name="limb_name" value="right"/>
      <arg name="base_xyz" value="$(arg right_xyz)"/>
      <arg name="variant" value="$(arg variant)"/>
      <arg name="model" value="$(arg model)"/>
      <arg name="limb" value="$(arg limb)"/>
      <arg name="sim_limb" value="$(arg right_sim_limb)"/>
      <arg name="steps_per_waypoint" value="$(arg steps_per_waypoint)"/>
    </include>
    <include file="$(find kt_bringup)/launch/rviz.launch">
      <arg name="start_rviz" value="false"/>
      <arg name="clicked_goals" value="$(arg clicked_goals)"/>
    </include>
  </group>
  <include if="$(arg use_rviz)" file="$(find kt_bringup)/launch/rviz.launch">
    <arg name="config" value="$(find kt_bringup)/config/two_limbs.rviz"/>
  </include>
</launch>

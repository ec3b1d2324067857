<!-- The simulated limb: kt_cosserat_sim's limb_sim.launch (its URDF, limb file and limb_sim_node), with the same
     arguments and defaults; every topic and parameter is described there.
     Example: roslaunch kt_bringup limb_sim.launch [limb:=my_limb.yaml] [respawn:=true] [limb_name:=left base_xyz:='0 0.5 0']
              rostopic pub -1 /kt/tendon_command kt_msgs/TendonForces '{tension: [5, 0, 0, 0]}' -->
<launch>
  <arg name="limb" default="$(find kt_cosserat_sim)/config/limb.yaml" doc="limb file: the limb model and its solver"/>
  <arg name="config" default="$(find kt_cosserat_sim)/config/limb_sim.yaml"
       doc="YAML of limb_sim_node's own parameters (rate, frames, markers, mocap, tendon_states)"/>
  <arg name="urdf" default="$(find kt_cosserat_sim)/urdf/limb.urdf" doc="URDF of the mount and nominal shape"/>
  <arg name="respawn" default="false"
       doc="restart limb_sim_node whenever it exits (a crash, rosnode kill); the limb restarts at rest and takes the latched /kt/tendon_command"/>
  <arg name="required" default="$(eval not respawn)"
       doc="end the launch when limb_sim_node exits (e.g. on a bad parameter); default: true unless respawn"/>
  <arg name="limb_name" default=""
       doc="the limb's name, the tf prefix of its frames (left: left/limb_base, left/limb_tip); empty: no prefix"/>
  <arg name="base_xyz" default="0 0 0" doc="m, the limb's mount moved by this in the world frame (limbs side by side)"/>
  <arg name="world_frame" default="world" doc="the URDF's root link: the world frame the limbs share (never prefixed)"/>
  <arg name="base_frame" default="limb_base" doc="the URDF's link of the base section (tf: limb_name/base_frame)"/>
  <arg name="tip_frame" default="limb_tip" doc="the URDF's link of the tip (tf: limb_name/tip_frame)"/>

  <include file="$(find kt_cosserat_sim)/launch/limb_sim.launch">
    <arg name="limb" value="$(arg limb)"/>
    <arg name="config" value="$(arg config)"/>
    <arg name="urdf" value="$(arg urdf)"/>
    <arg name="respawn" value="$(arg respawn)"/>
    <arg name="required" value="$(arg required)"/>
    <arg name="limb_name" value="$(arg limb_name)"/>
    <arg name="base_xyz" value="$(arg base_xyz)"/>
    <arg name="world_frame" value="$(arg world_frame)"/>
    <arg name="base_frame" value="$(arg base_frame)"/>
    <arg name="tip_frame" value="$(arg tip_frame)"/>
  </include>
</launch>

<!-- The simulated limb: loads the URDF as robot_description and the limb's parameters, starts limb_sim_node.
     Topics: kt/tendon_command (in, kt_msgs/TendonForces), kt/limb_state (kt_msgs/LimbState), kt/tip_pose
     (geometry_msgs/PoseStamped), kt/markers (visualization_msgs/MarkerArray), joint_states (sensor_msgs/JointState:
     the URDF's tendon joints, effort = applied tension), tf world -> limb_base -> limb_tip.
     Parameters: the limb file `limb` (model and solver; kt_cosserat_sim/docs/limb_file.md) as the text ~limb_yaml,
     then the node's own `config` (rate, markers, sensor-like outputs) into the node's private namespace; the frames
     from the arguments. One limb of several: limb_name:=left names its frames left/limb_base, left/limb_tip (the
     URDF's links but its root, through scripts/limb_urdf.py) under the shared world, base_xyz moves its mount in
     world; start it in a namespace of its own (<group ns="left">, kt_bringup's launch/two_limbs.launch) so its
     topics are apart. kt_bringup's limb_sim.launch is this launch under the same arguments.
     Example: roslaunch kt_cosserat_sim limb_sim.launch [limb:=my_limb.yaml] [respawn:=true] [limb_name:=left base_xyz:='0 0.5 0']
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

  <param name="robot_description"
         command="python3 $(find kt_cosserat_sim)/scripts/limb_urdf.py '$(arg urdf)' --prefix '$(arg limb_name)' --offset '$(arg base_xyz)'"/>
  <node pkg="kt_cosserat_sim" type="limb_sim_node" name="limb_sim_node" output="screen" required="$(arg required)"
        respawn="$(arg respawn)">
    <!-- The limb file's text, read by the node with the tools' reader (a rosparam load would drop the first of two
         sections of one name, where kt_forward refuses the file) -->
    <param name="limb_yaml" type="str" textfile="$(arg limb)"/>
    <rosparam command="load" file="$(arg config)"/>
    <param name="world_frame" value="$(arg world_frame)"/>
    <param name="base_frame" value="$(eval limb_name + '/' + base_frame if limb_name else base_frame)"/>
    <param name="tip_frame" value="$(eval limb_name + '/' + tip_frame if limb_name else tip_frame)"/>
  </node>
</launch>

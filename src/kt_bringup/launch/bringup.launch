<!-- The simulated limb (kt_cosserat_sim's limb_sim.launch) and the inverse kinematics node kt_inverse_node
     (kt_inverse's inverse_node.launch): goals in, tendon commands to the limb out. No player, no rviz.
     Topics: kt/goal (geometry_msgs/PointStamped), kt/goal_path (nav_msgs/Path) in; kt/tendon_command,
     kt/ik_result (kt_msgs/IkResult), kt/ik_markers, /diagnostics out; service kt_inverse_node/reset (std_srvs/Trigger).
     The tendons as joints (sensor_msgs/JointState, the URDF's tendon joints): joint_states (applied tensions, the
     limb) and kt/tendon_command_joint_states (commanded, the inverse node).
     The limb: `limb` (a limb file, kt_cosserat_sim/docs/limb_file.md) is the IK model's (kt_inverse_node ~model/)
     and the simulated limb's; `sim_limb` gives the simulated limb another one (a model mismatch).
     A model folder of kt_make_model (kt_inverse/docs/pipeline.md): model_dir:=DIR runs DIR/model.ktw with its
     variant (DIR/inverse_node.yaml), and DIR/limb.yaml is then the default `limb`.
     A shipped model by name (kt_inverse/models/README.md) or any weights file: model:=NAME_OR_FILE, its variant is
     the file's (a model trained with tendon friction wants a limb with the same tendon_friction). Without model:=,
     a limb:= with tendon_friction runs the variant's shipped model trained for it (the node logs which and why).
     Several limbs: each in a namespace of its own with its own limb_name (its tf frames limb_name/limb_base, ...)
     and base_xyz (its place in the shared world frame): launch/two_limbs.launch.
     Example: roslaunch kt_bringup bringup.launch variant:=ffnn [limb:=my_limb.yaml] [respawn:=true]
              roslaunch kt_bringup bringup.launch model:=kt_stream_mixture
              roslaunch kt_bringup bringup.launch model_dir:=$PWD/models/my_limb
              rostopic pub -1 /kt/goal geometry_msgs/PointStamped \
                '{header: {frame_id: limb_base}, point: {x: 0.212509, y: 0.070823, z: 0.177035}}' -->
<launch>
  <arg name="config" default="$(find kt_inverse)/config/inverse_node.yaml" doc="YAML of kt_inverse_node's parameters"/>
  <arg name="variant" default="stream" doc="window | stream | ffnn (overrides the config)"/>
  <arg name="model" default="config"
       doc="a shipped model's name (kt_stream_mixture_mu02, ...: kt_inverse/models/README.md) or a weights file, run with the variant it holds (overrides the config and variant); config: the config's model_file (its &quot;&quot;: the variant's shipped model for the limb's tendon friction)"/>
  <arg name="steps_per_waypoint" default="1" doc="model steps per waypoint (overrides the config)"/>
  <arg name="model_dir" default=""
       doc="a kt_make_model folder: DIR/model.ktw with the variant of DIR/inverse_node.yaml (over variant and the config's model_file; model:= still replaces the file), DIR/limb.yaml as the default limb and, with it, DIR/maneuvers.csv as the maneuver experience"/>
  <arg name="limb" default="$(eval str(model_dir) + '/limb.yaml' if model_dir else find('kt_cosserat_sim') + '/config/limb.yaml')"
       doc="limb file of the IK model (kt_inverse_node's ~model/) and, unless sim_limb is given, of the simulated limb (default: model_dir's limb.yaml, else kt_cosserat_sim's config/limb.yaml)"/>
  <arg name="sim_limb" default="$(arg limb)" doc="limb file of the simulated limb (default: limb)"/>
  <arg name="ik_model" default="$(arg limb)"
       doc="older name: a limb file for kt_inverse_node's ~model/ only (default: limb); none: the library's defaults"/>
  <arg name="respawn" default="false"
       doc="restart limb_sim_node and kt_inverse_node whenever one exits (a crash, rosnode kill); each recovers"/>
  <arg name="required" default="$(eval not respawn)"
       doc="end the whole launch when either node exits; default: true unless respawn (roslaunch allows one)"/>
  <arg name="sim_config" default="$(find kt_cosserat_sim)/config/limb_sim.yaml"
       doc="YAML of limb_sim_node's own parameters (limb_sim.launch's config)"/>
  <arg name="urdf" default="$(find kt_cosserat_sim)/urdf/limb.urdf" doc="URDF of the mount and nominal shape"/>
  <arg name="limb_name" default=""
       doc="the limb's name, the tf prefix of its frames (left: left/limb_base, left/limb_tip); empty: no prefix"/>
  <arg name="base_xyz" default="0 0 0" doc="m, the limb's mount moved by this in the world frame (limbs side by side)"/>
  <arg name="world_frame" default="world" doc="the URDF's root link: the world frame the limbs share (never prefixed)"/>
  <arg name="base_frame" default="limb_base" doc="the URDF's link of the base section (tf: limb_name/base_frame)"/>
  <arg name="tip_frame" default="limb_tip" doc="the URDF's link of the tip (tf: limb_name/tip_frame)"/>

  <include file="$(find kt_cosserat_sim)/launch/limb_sim.launch">
    <arg name="limb" value="$(arg sim_limb)"/>
    <arg name="config" value="$(arg sim_config)"/>
    <arg name="urdf" value="$(arg urdf)"/>
    <arg name="respawn" value="$(arg respawn)"/>
    <arg name="required" value="$(arg required)"/>
    <arg name="limb_name" value="$(arg limb_name)"/>
    <arg name="base_xyz" value="$(arg base_xyz)"/>
    <arg name="world_frame" value="$(arg world_frame)"/>
    <arg name="base_frame" value="$(arg base_frame)"/>
    <arg name="tip_frame" value="$(arg tip_frame)"/>
  </include>
  <include file="$(find kt_inverse)/launch/inverse_node.launch">
    <arg name="config" value="$(arg config)"/>
    <arg name="variant" value="$(arg variant)"/>
    <arg name="model" value="$(arg model)"/>
    <arg name="steps_per_waypoint" value="$(arg steps_per_waypoint)"/>
    <arg name="model_dir" value="$(arg model_dir)"/>
    <arg name="ik_model" value="$(arg ik_model)"/>
    <arg name="respawn" value="$(arg respawn)"/>
    <arg name="required" value="$(arg required)"/>
    <arg name="limb_name" value="$(arg limb_name)"/>
    <arg name="base_frame" value="$(arg base_frame)"/>
  </include>
</launch>

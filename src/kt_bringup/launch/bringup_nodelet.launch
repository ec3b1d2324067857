<!-- bringup.launch with both nodes as nodelets in one manager (kt_nodelet_manager): the simulated limb
     (kt_cosserat_sim/LimbSimNodelet) and the inverse kinematics (kt_inverse/InverseNodelet) exchange tendon commands
     and limb states as shared pointers, without serialization or TCP. The same arguments, topics, parameters and
     services as bringup.launch (the nodelets are named limb_sim_node and kt_inverse_node, so their private namespaces
     and kt_inverse_node/reset are bringup.launch's); required and respawn apply to the manager and both loaders (a
     nodelet whose parameters are refused logs FATAL and is not started; its loader exits). Goal -> command latency
     inside the manager: kt_inverse/LatencyNodelet (kt_inverse/docs/inverse_node.md, "Latency").
     Example: roslaunch kt_bringup bringup_nodelet.launch [variant:=ffnn] [limb:=my_limb.yaml]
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


  <node pkg="nodelet" type="nodelet" name="kt_nodelet_manager" args="manager" output="screen"
        required="$(arg required)" respawn="$(arg respawn)"/>

  <!-- limb_sim.launch's robot_description and parameters -->
  <param name="robot_description"
         command="python3 $(find kt_cosserat_sim)/scripts/limb_urdf.py '$(arg urdf)' --prefix '$(arg limb_name)' --offset '$(arg base_xyz)'"/>
  <node pkg="nodelet" type="nodelet" name="limb_sim_node" args="load kt_cosserat_sim/LimbSimNodelet kt_nodelet_manager"
        output="screen" required="$(arg required)" respawn="$(arg respawn)">
    <param name="limb_yaml" type="str" textfile="$(arg sim_limb)"/>
    <rosparam command="load" file="$(arg sim_config)"/>
    <param name="world_frame" value="$(arg world_frame)"/>
    <param name="base_frame" value="$(eval limb_name + '/' + base_frame if limb_name else base_frame)"/>
    <param name="tip_frame" value="$(eval limb_name + '/' + tip_frame if limb_name else tip_frame)"/>
  </node>

  <!-- bringup.launch's kt_inverse_node parameters -->
  <node pkg="nodelet" type="nodelet" name="kt_inverse_node" args="load kt_inverse/InverseNodelet kt_nodelet_manager"
        output="screen" required="$(arg required)" respawn="$(arg respawn)">
    <rosparam command="load" file="$(arg config)"/>
    <!-- model_dir: the folder's variant is that of its model (a param tag would win over any rosparam load) -->
    <param unless="$(eval model_dir != '')" name="variant" value="$(arg variant)"/>
    <rosparam if="$(eval model_dir != '')" command="load" file="$(arg model_dir)/inverse_node.yaml"/>
    <param if="$(eval model_dir != '')" name="model_file" value="$(arg model_dir)/model.ktw"/>
    <!-- model_dir with its own limb: its maneuver experience (read for a limb with tendon friction only) -->
    <param if="$(eval model_dir != '' and ik_model == model_dir + '/limb.yaml')" name="maneuver_experience"
           value="$(arg model_dir)/maneuvers.csv"/>
    <param if="$(eval model != 'config')" name="model_file" value="$(arg model)"/>
    <param name="steps_per_waypoint" value="$(arg steps_per_waypoint)"/>
    <param if="$(eval ik_model != 'none')" name="model/limb_yaml" type="str" textfile="$(arg ik_model)"/>
    <param name="base_frame" value="$(eval limb_name + '/' + base_frame if limb_name else base_frame)"/>
  </node>
</launch>

<!-- The simulated limb (limb_sim.launch) and the inverse kinematics node kt_inverse_node: goals in, tendon commands
     to the limb out. No player, no rviz.
     Topics: kt/goal (geometry_msgs/PointStamped), kt/goal_path (nav_msgs/Path) in; kt/tendon_command,
     kt/ik_result (kt_msgs/IkResult), kt/ik_markers, /diagnostics out; service kt_inverse_node/reset (std_srvs/Trigger).
     The limb: `limb` (a limb file, kt_cosserat_sim/docs/limb_file.md) is the IK model's (kt_inverse_node ~model/)
     and the simulated limb's; `sim_limb` gives the simulated limb another one (a model mismatch).
     A model folder of kt_make_model (kt_inverse/docs/pipeline.md): model_dir:=DIR runs DIR/model.ktw with its
     variant (DIR/inverse_node.yaml), and DIR/limb.yaml is then the default `limb`.
     A shipped model by name (kt_inverse/models/README.md) or any weights file: model:=NAME_OR_FILE, its variant is
     the file's (a model trained with tendon friction wants a limb with the same tendon_friction). Without model:=,
     a limb:= with tendon_friction runs the variant's shipped model trained for it (the node logs which and why).
     Example: roslaunch kt_bringup bringup.launch variant:=ffnn [limb:=my_limb.yaml] [respawn:=true]
              roslaunch kt_bringup bringup.launch model:=kt_stream_mixture
              roslaunch kt_bringup bringup.launch model_dir:=$PWD/models/my_limb
              rostopic pub -1 /kt/goal geometry_msgs/PointStamped \
                '{header: {frame_id: limb_base}, point: {x: 0.212509, y: 0.070823, z: 0.177035}}' -->
<launch>
  <arg name="config" default="$(find kt_bringup)/config/inverse_node.yaml" doc="YAML of kt_inverse_node's parameters"/>
  <arg name="variant" default="stream" doc="window | stream | ffnn (overrides the config)"/>
  <arg name="model" default="config"
       doc="a shipped model's name (kt_stream_mixture_mu02, ...: kt_inverse/models/README.md) or a weights file, run with the variant it holds (overrides the config and variant); config: the config's model_file (its &quot;&quot;: the variant's shipped model for the limb's tendon friction)"/>
  <arg name="steps_per_waypoint" default="1" doc="model steps per waypoint (overrides the config)"/>
  <arg name="model_dir" default=""
       doc="a kt_make_model folder: DIR/model.ktw with the variant of DIR/inverse_node.yaml (over variant and the config's model_file; model:= still replaces the file), DIR/limb.yaml as the default limb"/>
  <arg name="limb" default="$(eval str(model_dir) + '/limb.yaml' if model_dir else find('kt_bringup') + '/config/limb.yaml')"
       doc="limb file of the IK model (kt_inverse_node's ~model/) and, unless sim_limb is given, of the simulated limb (default: model_dir's limb.yaml, else config/limb.yaml)"/>
  <arg name="sim_limb" default="$(arg limb)" doc="limb file of the simulated limb (default: limb)"/>
  <arg name="ik_model" default="$(arg limb)"
       doc="older name: a limb file for kt_inverse_node's ~model/ only (default: limb); none: the library's defaults"/>
  <arg name="respawn" default="false"
       doc="restart limb_sim_node and kt_inverse_node whenever one exits (a crash, rosnode kill); each recovers"/>
  <arg name="required" default="$(eval not respawn)"
       doc="end the whole launch when either node exits; default: true unless respawn (roslaunch allows one)"/>

  <include file="$(find kt_bringup)/launch/limb_sim.launch">
    <arg name="limb" value="$(arg sim_limb)"/>
    <arg name="respawn" value="$(arg respawn)"/>
    <arg name="required" value="$(arg required)"/>
  </include>
  <node pkg="kt_inverse" type="kt_inverse_node" name="kt_inverse_node" output="screen" required="$(arg required)"
        respawn="$(arg respawn)">
    <rosparam command="load" file="$(arg config)"/>
    <!-- model_dir: the folder's variant is that of its model (a param tag would win over any rosparam load) -->
    <param unless="$(eval model_dir != '')" name="variant" value="$(arg variant)"/>
    <rosparam if="$(eval model_dir != '')" command="load" file="$(arg model_dir)/inverse_node.yaml"/>
    <param if="$(eval model_dir != '')" name="model_file" value="$(arg model_dir)/model.ktw"/>
    <param if="$(eval model != 'config')" name="model_file" value="$(arg model)"/>
    <param name="steps_per_waypoint" value="$(arg steps_per_waypoint)"/>
    <param if="$(eval ik_model != 'none')" name="model/limb_yaml" type="str" textfile="$(arg ik_model)"/>
  </node>
</launch>

<!-- kt_inverse_node alone: goals in, tendon commands out, for a limb (simulated or real) that publishes kt/limb_state
     (kt_cosserat_sim's limb_sim.launch, or kt_bringup's real_limb.launch).
     Topics: kt/goal (geometry_msgs/PointStamped), kt/goal_path (nav_msgs/Path), kt/limb_state in; kt/tendon_command,
     kt/tendon_command_joint_states, kt/ik_result (kt_msgs/IkResult), kt/ik_markers, /diagnostics out; service
     kt_inverse_node/reset (std_srvs/Trigger), action kt/reach_tip. Parameters: docs/inverse_node.md.
     The node's parameters: `config` (config/inverse_node.yaml), then the arguments below over it. The IK model
     (~model/) is the limb file `ik_model`. A model folder of kt_make_model (docs/pipeline.md): model_dir:=DIR runs
     DIR/model.ktw with its variant (DIR/inverse_node.yaml), and DIR/limb.yaml is then the default `ik_model`.
     kt_bringup's bringup.launch starts it beside the simulated limb.
     Example: roslaunch kt_inverse inverse_node.launch variant:=ffnn [ik_model:=my_limb.yaml] [model:=kt_stream_mixture] -->
<launch>
  <arg name="config" default="$(find kt_inverse)/config/inverse_node.yaml" doc="YAML of kt_inverse_node's parameters"/>
  <arg name="variant" default="stream" doc="window | stream | ffnn (overrides the config)"/>
  <arg name="model" default="config"
       doc="a shipped model's name (kt_stream_mixture_mu02, ...: models/README.md) or a weights file, run with the variant it holds (overrides the config and variant); config: the config's model_file (its &quot;&quot;: the variant's shipped model for the limb's tendon friction)"/>
  <arg name="steps_per_waypoint" default="1" doc="model steps per waypoint (overrides the config)"/>
  <arg name="model_dir" default=""
       doc="a kt_make_model folder: DIR/model.ktw with the variant of DIR/inverse_node.yaml (over variant and the config's model_file; model:= still replaces the file), DIR/limb.yaml as the default ik_model and, with it, DIR/maneuvers.csv as the maneuver experience"/>
  <arg name="ik_model" default="$(eval str(model_dir) + '/limb.yaml' if model_dir else find('kt_cosserat_sim') + '/config/limb.yaml')"
       doc="limb file of the IK model (~model/; default: model_dir's limb.yaml, else kt_cosserat_sim's config/limb.yaml); none: the library's defaults"/>
  <arg name="respawn" default="false" doc="restart kt_inverse_node whenever it exits (a crash, rosnode kill)"/>
  <arg name="required" default="$(eval not respawn)"
       doc="end the launch when kt_inverse_node exits; default: true unless respawn"/>
  <arg name="limb_name" default=""
       doc="the limb's name, the tf prefix of its frames (left: left/limb_base); empty: no prefix"/>
  <arg name="base_frame" default="limb_base" doc="the limb's base section, the frame of the model (tf: limb_name/base_frame)"/>

  <node pkg="kt_inverse" type="kt_inverse_node" name="kt_inverse_node" output="screen" required="$(arg required)"
        respawn="$(arg respawn)">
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

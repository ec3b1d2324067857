<!-- The real-limb path (docs/real_limb.md): sensors -> limb_state_assembler -> kt_inverse_node -> tendons.
     With simulate:=true (the default) the "real" limb is limb_sim_node with its own limb file (sim_limb, by default
     config/limb_stiffer.yaml: E x1.2 against the IK model's config/limb.yaml), publishing what a motion-capture
     system and load cells would: kt/mocap/tip (PoseStamped in world, `noise` m per axis, `delay` s late) and
     kt/tendon_states (JointState tendon1..4). Its own exact state is moved to kt/sim/limb_state (ground truth for
     tests; nothing in the path reads it). limb_state_assembler pairs the two into kt/limb_state; kt_inverse_node
     (exact IK: refine and closed-loop correction on) turns goals into kt/tendon_command and judges each command
     by the median of `average_samples` states.
     A real limb: simulate:=false, and your drivers publish kt/mocap/tip (any frame tf2 can transform to limb_base;
     a marker off the tip: tip_offset) and kt/tendon_states (or kt/tendon_forces, tension_source:=tendon_forces),
     and apply kt/tendon_command; tf must know the marker's frame (e.g. the mount world -> limb_base).
     Example: roslaunch kt_bringup real_limb.launch [noise:=0.001] [delay:=0.02] [sim_limb:=my_limb.yaml] [model_dir:=DIR]
              roslaunch kt_bringup real_limb.launch model:=kt_stream_mixture_mu02
              rostopic pub -1 /kt/goal geometry_msgs/PointStamped \
                '{header: {frame_id: limb_base}, point: {x: 0.212509, y: 0.070823, z: 0.177035}}' -->
<launch>
  <arg name="simulate" default="true" doc="run limb_sim_node as the limb; false: your sensor drivers and actuators"/>
  <arg name="model_dir" default=""
       doc="a model folder of kt_make_model (kt_inverse/docs/pipeline.md): its model.ktw, variant, limb.yaml and (with that limb) maneuvers.csv; empty: the config's model"/>
  <arg name="model" default="config"
       doc="a shipped model's name (kt_inverse/models/README.md) or a weights file, run with the variant it holds (over model_dir's model.ktw); config: model_dir's, else the config's model"/>
  <arg name="limb" default="$(eval str(model_dir) + '/limb.yaml' if model_dir else find('kt_cosserat_sim') + '/config/limb.yaml')"
       doc="limb file of the IK model (kt_inverse_node ~model/); default: model_dir's limb.yaml, else config/limb.yaml"/>
  <arg name="sim_limb" default="$(find kt_bringup)/config/limb_stiffer.yaml" doc="limb file of the simulated limb"/>
  <arg name="urdf" default="$(find kt_cosserat_sim)/urdf/limb.urdf" doc="URDF of the mount (world -> limb_base)"/>
  <arg name="noise" default="0.001" doc="m, standard deviation of the simulated mocap noise per axis"/>
  <arg name="delay" default="0.02" doc="s from a mocap sample's stamp to its publication (whole periods of mocap_rate)"/>
  <arg name="mocap_rate" default="100.0" doc="Hz of the simulated mocap and load cells"/>
  <arg name="seed" default="1" doc="of the simulated mocap noise"/>
  <arg name="mocap_frame" default="" doc="frame of the simulated mocap pose: empty (world) or limb_base"/>
  <arg name="marker_offset" default="[0.0, 0.0, 0.0]" doc="m, the simulated marker in limb_tip (tip_offset: its negative)"/>
  <arg name="tension_source" default="joint_state" doc="joint_state (kt/tendon_states) or tendon_forces (kt/tendon_forces)"/>
  <arg name="tip_offset" default="[0.0, 0.0, 0.0]" doc="m, the tip in the marker's frame"/>
  <arg name="config" default="$(find kt_inverse)/config/inverse_node.yaml" doc="YAML of kt_inverse_node's parameters"/>
  <arg name="average_samples" default="20" doc="states per command whose median judges it (noise / ~sqrt(N / 1.57))"/>
  <arg name="settle_time" default="0.0" doc="s after a command before its states count (a real limb: its settling time)"/>
  <arg name="steps_per_waypoint" default="10" doc="commands per goal: the refined one and its corrections"/>
  <arg name="tolerance" default="0.001" doc="m, a goal ends when the averaged measured tip is this close"/>
  <arg name="required" default="true" doc="end the launch when a node exits"/>

  <group if="$(arg simulate)">
    <param name="robot_description" textfile="$(arg urdf)"/>
    <node pkg="kt_cosserat_sim" type="limb_sim_node" name="limb_sim_node" output="screen" required="$(arg required)">
      <rosparam command="load" file="$(find kt_cosserat_sim)/config/limb_sim.yaml"/>
      <param name="limb_yaml" type="str" textfile="$(arg sim_limb)"/>
      <remap from="kt/limb_state" to="kt/sim/limb_state"/>
      <remap from="kt/tip_pose" to="kt/sim/tip_pose"/>
      <param name="mocap/enabled" value="true"/>
      <param name="mocap/rate" value="$(arg mocap_rate)"/>
      <param name="mocap/noise_std" value="$(arg noise)"/>
      <param name="mocap/delay" value="$(arg delay)"/>
      <param name="mocap/seed" value="$(arg seed)"/>
      <param name="mocap/frame" value="$(arg mocap_frame)"/>
      <rosparam param="mocap/marker_offset" subst_value="true">$(arg marker_offset)</rosparam>
      <param name="tendon_states/enabled" value="true"/>
      <param name="tendon_states/rate" value="$(arg mocap_rate)"/>
    </node>
  </group>

  <node pkg="kt_bringup" type="limb_state_assembler" name="limb_state_assembler" output="screen"
        required="$(arg required)">
    <param name="tension_source" value="$(arg tension_source)"/>
    <rosparam param="tip_offset" subst_value="true">$(arg tip_offset)</rosparam>
  </node>

  <node pkg="kt_inverse" type="kt_inverse_node" name="kt_inverse_node" output="screen" required="$(arg required)">
    <rosparam command="load" file="$(arg config)"/>
    <rosparam if="$(eval model_dir != '')" command="load" file="$(arg model_dir)/inverse_node.yaml"/>
    <param if="$(eval model_dir != '')" name="model_file" value="$(arg model_dir)/model.ktw"/>
    <!-- model_dir with its own limb: its maneuver experience (read for a limb with tendon friction only) -->
    <param if="$(eval model_dir != '' and limb == model_dir + '/limb.yaml')" name="maneuver_experience"
           value="$(arg model_dir)/maneuvers.csv"/>
    <param if="$(eval model != 'config')" name="model_file" value="$(arg model)"/>
    <param name="model/limb_yaml" type="str" textfile="$(arg limb)"/>
    <param name="refine" value="true"/>
    <param name="steps_per_waypoint" value="$(arg steps_per_waypoint)"/>
    <param name="tolerance" value="$(arg tolerance)"/>
    <param name="average_samples" value="$(arg average_samples)"/>
    <param name="settle_time" value="$(arg settle_time)"/>
  </node>
</launch>

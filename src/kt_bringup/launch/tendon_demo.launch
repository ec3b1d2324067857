<!-- The tendon demo: the simulated limb driven through a scripted tendon sequence (no inverse kinematics).
     tendon_sequence_player publishes each step of `sequence` on kt/tendon_command, waits for the limb's state,
     prints a table of the tip per step and writes it as CSV to `output` (step,T1_N..T4_N,x_m,y_m,z_m,converged,label;
     tip in limb_base, metres), then ends the launch as Ctrl-C does (end_launch; a required node's exit would end it
     with a red "REQUIRED process has died"); it stays required, so a player that fails or crashes still ends the
     launch with that error.
     Run: roslaunch kt_bringup tendon_demo.launch [output_dir:=DIR] [sequence:=FILE] [hold:=SECONDS]
          [subscribers:=N] -->
<launch>
  <arg name="output_dir" default="$(optenv PWD .)/demo_output"
       doc="folder of the demo's results (default: demo_output/ in the directory roslaunch was started from)"/>
  <arg name="output" default="$(arg output_dir)/demo_tip_positions.csv" doc="CSV of the tip per step"/>
  <arg name="sequence" default="$(find kt_bringup)/config/demo_sequence.csv" doc="CSV of steps label,T1,T2,T3,T4"/>
  <arg name="hold" default="0.25" doc="seconds the limb stays at each step (for rviz)"/>
  <arg name="limb" default="$(find kt_cosserat_sim)/config/limb.yaml" doc="limb file: the limb model and its solver"/>
  <arg name="config" default="$(find kt_cosserat_sim)/config/limb_sim.yaml" doc="YAML of limb_sim_node's own parameters"/>
  <arg name="urdf" default="$(find kt_cosserat_sim)/urdf/limb.urdf" doc="URDF of the mount and nominal shape"/>
  <arg name="subscribers" default="1"
       doc="subscribers of kt/tendon_command the player waits for before the first step: 1 is the simulator; 2 with a
            rosbag record of the commands, so that the bag holds every one"/>
  <arg name="required" default="true" doc="end the launch when the player is done (false: keep the limb running)"/>

  <include file="$(find kt_cosserat_sim)/launch/limb_sim.launch">
    <arg name="limb" value="$(arg limb)"/>
    <arg name="config" value="$(arg config)"/>
    <arg name="urdf" value="$(arg urdf)"/>
  </include>

  <node pkg="kt_bringup" type="tendon_sequence_player" name="tendon_sequence_player" output="screen"
        required="$(arg required)">
    <param name="sequence_file" value="$(arg sequence)"/>
    <param name="output_file" value="$(arg output)"/>
    <param name="hold" value="$(arg hold)"/>
    <param name="subscribers" value="$(arg subscribers)"/>
    <param name="end_launch" value="$(arg required)"/>
  </node>
</launch>

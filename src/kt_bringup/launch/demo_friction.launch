<!-- The demo (demo.launch) on a hysteretic limb: the simulated limb and the IK model both have tendon friction 0.2
     (config/limb_mu02.yaml), the IK's warm start is the shipped KT-stream trained on friction data at that mu
     (kt_stream_mixture_mu02); kt_inverse_node plans approach maneuvers and corrections (kt_inverse/docs/inverse_node.md,
     "Tendon friction"), up to steps_per_waypoint commands per goal, until the tip is within 0.5 mm. A short circle
     (count goals; each takes seconds of planning), the tracking report and the picture (tip trail over the goals) in
     output_dir, and the launch ends by itself. sim_limb:=FILE runs another simulated limb (a model mismatch, e.g. a
     limb file with friction and a stiffer silicone).
     Run: roslaunch kt_bringup demo_friction.launch [output_dir:=DIR] [count:=N] [sim_limb:=FILE] -->
<launch>
  <arg name="output_dir" default="$(optenv PWD .)/demo_output"
       doc="folder of the demo's results (default: demo_output/ in the directory roslaunch was started from)"/>
  <arg name="limb" default="$(find kt_bringup)/config/limb_mu02.yaml" doc="limb file of the IK model and the simulated limb"/>
  <arg name="sim_limb" default="$(arg limb)" doc="limb file of the simulated limb (default: limb)"/>
  <arg name="model" default="kt_stream_mixture_mu02" doc="the IK's warm start: a shipped model's name or a weights file"/>
  <arg name="count" default="12" doc="goals on the circle"/>
  <arg name="steps_per_waypoint" default="10" doc="commands per goal at most, maneuvers and corrections included"/>
  <arg name="tolerance" default="0.0005" doc="m: a goal ends once the measured tip is this close"/>
  <arg name="settle" default="10" doc="s without a new command before the report is final (a plan takes seconds)"/>
  <arg name="timeout" default="240" doc="s after which the report is written and the demo fails"/>

  <include file="$(find kt_bringup)/launch/demo.launch">
    <arg name="output_dir" value="$(arg output_dir)"/>
    <arg name="limb" value="$(arg limb)"/>
    <arg name="sim_limb" value="$(arg sim_limb)"/>
    <arg name="model" value="$(arg model)"/>
    <arg name="steps_per_waypoint" value="$(arg steps_per_waypoint)"/>
    <arg name="count" value="$(arg count)"/>
    <arg name="loops" value="1"/>
    <arg name="timeout" value="$(arg timeout)"/>
  </include>
  <param name="kt_inverse_node/tolerance" value="$(arg tolerance)"/>
  <!-- The trail holds every limb state (20 Hz): enough for the whole run, so that the picture shows all of it. -->
  <param name="kt_inverse_node/trail_length" value="6000"/>
  <!-- A goal has a result after its first command's state; its plan's further commands come seconds apart. -->
  <param name="tracking_report/goals" value="$(arg count)"/>
  <param name="tracking_report/settle" value="$(arg settle)"/>
</launch>

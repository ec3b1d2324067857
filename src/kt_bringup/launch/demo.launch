<!-- The full demo: the simulated limb and the inverse-kinematics node (bringup.launch) follow a goal trajectory of
     waypoint_player on kt/goal. tracking_report_node writes the tracking error per goal (achieved tip, error) and its
     summary (mean, std, max in mm) to `report` and ends the launch once the trajectory is over (as Ctrl-C does: a
     required node's exit would end it with a red "REQUIRED process has died"); marker_snapshot_node renders the limb
     off-screen and writes `snapshot` (PNG) at shutdown. Headless by default; use_rviz:=true adds rviz (needs a
     display). With loops:=0 the trajectory repeats until Ctrl-C, which writes the report (no timeout then).
     Run: roslaunch kt_bringup demo.launch [output_dir:=DIR] [shape:=circle|figure_eight|random|file] [file:=GOALS]
          [rate:=HZ] [count:=N] [loops:=N] [variant:=window|stream|ffnn] [use_rviz:=true] -->
<launch>
  <arg name="output_dir" default="$(optenv PWD .)/demo_output"
       doc="folder of the demo's results (default: demo_output/ in the directory roslaunch was started from)"/>
  <arg name="report" default="$(arg output_dir)/tracking_report.csv" doc="tracking error per goal, then the summary"/>
  <arg name="snapshot" default="$(arg output_dir)/limb_snapshot.png" doc="off-screen picture of the limb"/>
  <arg name="use_snapshot" default="true" doc="run marker_snapshot_node"/>
  <arg name="use_rviz" default="false" doc="start rviz (rviz.launch; needs a display)"/>
  <arg name="variant" default="stream" doc="inverse model: window, stream or ffnn (the shipped model of the variant)"/>
  <arg name="model" default="config" doc="bringup.launch's model: a shipped model's name or a weights file (over variant)"/>
  <arg name="limb" default="$(find kt_cosserat_sim)/config/limb.yaml" doc="bringup.launch's limb: the limb file of the IK model and the simulated limb"/>
  <arg name="sim_limb" default="$(arg limb)" doc="bringup.launch's sim_limb: another limb file for the simulated limb"/>
  <arg name="steps_per_waypoint" default="1" doc="commands per goal at most (bringup.launch's; maneuvers and corrections count)"/>
  <arg name="shape" default="circle" doc="circle, figure_eight, random or file"/>
  <arg name="file" default="none" doc="waypoint file for shape file: x y z per line, metres"/>
  <arg name="rate" default="2.0" doc="goals per second"/>
  <arg name="count" default="24" doc="points per pass (circle, figure_eight, random)"/>
  <arg name="loops" default="1" doc="passes over the trajectory; 0: forever"/>
  <arg name="timeout" default="300" doc="s after which the report is written and the demo fails (not with loops 0)"/>
  <arg name="limb_name" default=""
       doc="bringup.launch's limb_name: the tf prefix of the limb's frames (the goals' and the picture's frame follow); run the demo in a namespace of that name"/>
  <arg name="base_xyz" default="0 0 0" doc="bringup.launch's base_xyz: m, the limb's mount moved by this in world"/>
  <arg name="base" value="$(eval limb_name + '/limb_base' if limb_name else 'limb_base')"/>

  <include file="$(find kt_bringup)/launch/bringup.launch">
    <arg name="variant" value="$(arg variant)"/>
    <arg name="model" value="$(arg model)"/>
    <arg name="limb" value="$(arg limb)"/>
    <arg name="sim_limb" value="$(arg sim_limb)"/>
    <arg name="steps_per_waypoint" value="$(arg steps_per_waypoint)"/>
    <arg name="limb_name" value="$(arg limb_name)"/>
    <arg name="base_xyz" value="$(arg base_xyz)"/>
  </include>

  <node pkg="kt_bringup" type="waypoint_player" name="waypoint_player" output="screen">
    <rosparam command="load" file="$(find kt_bringup)/config/waypoints.yaml"/>
    <param name="shape" value="$(arg shape)"/>
    <param if="$(eval file != 'none')" name="file" value="$(arg file)"/>
    <param name="rate" value="$(arg rate)"/>
    <param name="count" value="$(arg count)"/>
    <param name="loops" value="$(arg loops)"/>
    <param name="frame" value="$(arg base)"/>
  </node>

  <node pkg="kt_bringup" type="tracking_report_node" name="tracking_report" output="screen">
    <param name="output" value="$(arg report)"/>
    <param name="timeout" value="$(eval 0 if loops == 0 else timeout)"/>
    <param name="end_launch" value="true"/>
  </node>

  <node if="$(arg use_snapshot)" pkg="kt_bringup" type="marker_snapshot_node" name="marker_snapshot" output="screen">
    <param name="output" value="$(arg snapshot)"/>
    <param name="frame" value="$(arg base)"/>
  </node>

  <include if="$(arg use_rviz)" file="$(find kt_bringup)/launch/rviz.launch"/>
</launch>

<!-- The simulated limb and the inverse-kinematics node (bringup.launch) with `rosbag record` of the session: goals
     (kt/goal, kt/goal_path), commands (kt/tendon_command), limb states (kt/limb_state), and what rviz shows of it,
     so that the bag can be watched (replay.launch watch:=true): tf (/tf, /tf_static), the tip (kt/tip_pose), the
     markers (kt/markers, kt/ik_markers, kt/goal_markers), the goals' outcomes (kt/ik_result) and the tendons as joints
     (joint_states, kt/tendon_command_joint_states). Send goals from anywhere (waypoint_player, rostopic pub); Ctrl-C
     closes the bag. Goals sent before the recorder subscribed are not in the bag (waypoint_player waits
     ~start_delay after its first subscriber). The names are absolute (a bag keeps them as given, and kt_bag_report
     and replay.launch read /kt/...): the limb of the root namespace.
     Run: roslaunch kt_bringup record.launch [bag:=/tmp/kt_session.bag] [variant:=ffnn]
          rosrun kt_bringup waypoint_player _loops:=1
          rosrun kt_bringup kt_bag_report /tmp/kt_session.bag -->
<launch>
  <arg name="bag" default="/tmp/kt_session.bag" doc="bag file to write (its folder must exist)"/>
  <arg name="variant" default="stream" doc="inverse model: window, stream or ffnn"/>
  <arg name="model" default="config" doc="a shipped model's name or a weights file (bringup.launch's model); config: inverse_node.yaml's (the shipped model of the variant)"/>
  <arg name="steps_per_waypoint" default="1" doc="model steps per waypoint"/>
  <arg name="limb" default="$(find kt_cosserat_sim)/config/limb.yaml" doc="limb file of the IK model and the simulated limb (bringup.launch's limb)"/>
  <arg name="sim_limb" default="$(arg limb)" doc="limb file of the simulated limb (bringup.launch's sim_limb)"/>

  <include file="$(find kt_bringup)/launch/bringup.launch">
    <arg name="variant" value="$(arg variant)"/>
    <arg name="model" value="$(arg model)"/>
    <arg name="steps_per_waypoint" value="$(arg steps_per_waypoint)"/>
    <arg name="limb" value="$(arg limb)"/>
    <arg name="sim_limb" value="$(arg sim_limb)"/>
  </include>
  <node pkg="rosbag" type="record" name="kt_record" output="screen"
        args="-O $(arg bag) /kt/goal /kt/goal_path /kt/tendon_command /kt/limb_state /tf /tf_static /kt/tip_pose
              /kt/markers /kt/ik_markers /kt/goal_markers /kt/ik_result /joint_states /kt/tendon_command_joint_states"/>
</launch>

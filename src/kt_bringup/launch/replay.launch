<!-- A recorded session (record.launch), in one of two ways:
     - goals (the default): the goals of the bag into a fresh simulated limb and inverse-kinematics node
       (bringup.launch): `rosbag play` of kt/goal and kt/goal_path only, with their recorded stamps and spacing, once
       the inverse node subscribes. With record:=FILE the replay's goals, commands and states are recorded too, for
       kt_bag_report or a comparison.
     - watch:=true: the whole bag as it was recorded, nothing started but the player (and rviz with use_rviz:=true):
       tf, the tip pose, the markers, ik_result, joint_states. It plays on the bag's clock (`rosbag play clock`,
       /use_sim_time true on the master), so rviz shows the session at its recorded pace.
     The launch runs until Ctrl-C; with exit_at_end:=true it ends by itself end_delay s after the bag's end, as Ctrl-C
     would (kt_bringup's play_to_end), and at once with the player's error when the bag cannot be played.
     Run: roslaunch kt_bringup replay.launch [bag:=/tmp/kt_session.bag] [variant:=ffnn] [record:=/tmp/replay.bag]
          roslaunch kt_bringup replay.launch watch:=true use_rviz:=true [exit_at_end:=true] -->
<launch>
  <arg name="bag" default="/tmp/kt_session.bag" doc="bag recorded by record.launch"/>
  <arg name="watch" default="false" doc="play the whole bag for rviz (no limb, no inverse node); false: replay its goals"/>
  <arg name="use_rviz" default="false" doc="start rviz (rviz.launch) beside the replay"/>
  <arg name="exit_at_end" default="false" doc="end the launch end_delay s after the bag has been played"/>
  <arg name="end_delay" default="2.0" doc="s from the bag's end to the launch's end (exit_at_end): e.g. the last goal's command"/>
  <arg name="record" default="none" doc="goals: bag of the replay's goals, commands and limb states; none: no recording"/>
  <arg name="delay" default="1.0" doc="s between the player's start (goals: the inverse node subscribing) and the first message"/>
  <arg name="variant" default="stream" doc="inverse model: window, stream or ffnn"/>
  <arg name="model" default="config" doc="a shipped model's name or a weights file (bringup.launch's model); config: inverse_node.yaml's (the shipped model of the variant)"/>
  <arg name="steps_per_waypoint" default="1" doc="model steps per waypoint"/>
  <arg name="limb" default="$(find kt_cosserat_sim)/config/limb.yaml" doc="limb file of the IK model and the simulated limb (bringup.launch's limb)"/>
  <arg name="sim_limb" default="$(arg limb)" doc="limb file of the simulated limb (bringup.launch's sim_limb)"/>

  <arg name="play_options" value="$(eval ('--quiet --clock --delay=' + str(delay)) if watch else ('--quiet --wait-for-subscribers --delay=' + str(delay) + ' --topics /kt/goal /kt/goal_path'))"/>

  <group unless="$(arg watch)">
    <include file="$(find kt_bringup)/launch/bringup.launch">
      <arg name="variant" value="$(arg variant)"/>
      <arg name="model" value="$(arg model)"/>
      <arg name="steps_per_waypoint" value="$(arg steps_per_waypoint)"/>
      <arg name="limb" value="$(arg limb)"/>
      <arg name="sim_limb" value="$(arg sim_limb)"/>
    </include>
    <node if="$(eval record != 'none')" pkg="rosbag" type="record" name="kt_replay_record" output="screen"
          args="-O $(arg record) /kt/goal /kt/tendon_command /kt/limb_state"/>
  </group>
  <!-- The bag's clock for everything this launch starts (set before any node) -->
  <param if="$(arg watch)" name="/use_sim_time" value="true"/>

  <node unless="$(arg exit_at_end)" pkg="rosbag" type="play" name="kt_replay" output="screen"
        args="$(arg bag) $(arg play_options)"/>
  <node if="$(arg exit_at_end)" pkg="kt_bringup" type="play_to_end" name="kt_replay" output="screen" required="true"
        args="$(arg play_options)">
    <param name="bag" value="$(arg bag)"/>
    <param name="end_delay" value="$(arg end_delay)"/>
  </node>
  <include if="$(arg use_rviz)" file="$(find kt_bringup)/launch/rviz.launch"/>
</launch>

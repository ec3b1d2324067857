<!-- Replays the goals of a recorded session (record.launch) into a fresh simulated limb and inverse-kinematics node
     (bringup.launch): `rosbag play` of kt/goal and kt/goal_path only, with their recorded stamps and spacing, once
     the inverse node subscribes. The limb keeps its last pose after the bag ends (Ctrl-C to stop). With
     record:=FILE the replay's goals, commands and states are recorded too, for kt_bag_report or a comparison.
     Run: roslaunch kt_bringup replay.launch [bag:=/tmp/kt_session.bag] [variant:=ffnn] [record:=/tmp/replay.bag] -->
<launch>
  <arg name="bag" default="/tmp/kt_session.bag" doc="bag recorded by record.launch"/>
  <arg name="record" default="none" doc="bag of the replay's goals, commands and limb states; none: no recording"/>
  <arg name="delay" default="1.0" doc="s between the inverse node subscribing and the first goal"/>
  <arg name="variant" default="stream" doc="inverse model: window, stream or ffnn"/>
  <arg name="model" default="config" doc="a shipped model's name or a weights file (bringup.launch's model); config: inverse_node.yaml's (the shipped model of the variant)"/>
  <arg name="steps_per_waypoint" default="1" doc="model steps per waypoint"/>

  <include file="$(find kt_bringup)/launch/bringup.launch">
    <arg name="variant" value="$(arg variant)"/>
    <arg name="model" value="$(arg model)"/>
    <arg name="steps_per_waypoint" value="$(arg steps_per_waypoint)"/>
  </include>
  <node pkg="rosbag" type="play" name="kt_replay" output="screen"
        args="$(arg bag) --quiet --wait-for-subscribers --delay=$(arg delay) --topics /kt/goal /kt/goal_path"/>
  <node if="$(eval record != 'none')" pkg="rosbag" type="record" name="kt_replay_record" output="screen"
        args="-O $(arg record) /kt/goal /kt/tendon_command /kt/limb_state"/>
</launch>

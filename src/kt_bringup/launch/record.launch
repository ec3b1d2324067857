<!-- The simulated limb and the inverse-kinematics node (bringup.launch) with `rosbag record` of the session: goals
     (kt/goal, kt/goal_path), commands (kt/tendon_command), limb states (kt/limb_state) and the mount (/tf_static).
     Send goals from anywhere (waypoint_player, rostopic pub); Ctrl-C closes the bag. Goals sent before the recorder
     subscribed are not in the bag (waypoint_player waits ~start_delay after its first subscriber).
     Run: roslaunch kt_bringup record.launch [bag:=/tmp/kt_session.bag] [variant:=ffnn]
          rosrun kt_bringup waypoint_player _loops:=1
          rosrun kt_bringup kt_bag_report /tmp/kt_session.bag -->
<launch>
  <arg name="bag" default="/tmp/kt_session.bag" doc="bag file to write (its folder must exist)"/>
  <arg name="variant" default="stream" doc="inverse model: window, stream or ffnn"/>
  <arg name="model" default="config" doc="a shipped model's name or a weights file (bringup.launch's model); config: inverse_node.yaml's (the shipped model of the variant)"/>
  <arg name="steps_per_waypoint" default="1" doc="model steps per waypoint"/>

  <include file="$(find kt_bringup)/launch/bringup.launch">
    <arg name="variant" value="$(arg variant)"/>
    <arg name="model" value="$(arg model)"/>
    <arg name="steps_per_waypoint" value="$(arg steps_per_waypoint)"/>
  </include>
  <node pkg="rosbag" type="record" name="kt_record" output="screen"
        args="-O $(arg bag) /kt/goal /kt/goal_path /kt/tendon_command /kt/limb_state /tf_static"/>
</launch>

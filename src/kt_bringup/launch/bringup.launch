<!-- The simulated limb (limb_sim.launch) and the inverse kinematics node kt_inverse_node: goals in, tendon commands
     to the limb out. No player, no rviz.
     Topics: kt/goal (geometry_msgs/PointStamped), kt/goal_path (nav_msgs/Path) in; kt/tendon_command,
     kt/ik_markers, /diagnostics out; service kt_inverse_node/reset (std_srvs/Trigger).
     Example: roslaunch kt_bringup bringup.launch variant:=ffnn
              rostopic pub -1 /kt/goal geometry_msgs/PointStamped \
                '{header: {frame_id: limb_base}, point: {x: 0.212509, y: 0.070823, z: 0.177035}}' -->
<launch>
  <arg name="config" default="$(find kt_bringup)/config/inverse_node.yaml" doc="YAML of kt_inverse_node's parameters"/>
  <arg name="variant" default="stream" doc="window | stream | ffnn (overrides the config)"/>
  <arg name="model" default="" doc="weights file; empty: the shipped model of the variant"/>
  <arg name="steps_per_waypoint" default="1" doc="model steps per waypoint (overrides the config)"/>

  <include file="$(find kt_bringup)/launch/limb_sim.launch"/>
  <node pkg="kt_inverse" type="kt_inverse_node" name="kt_inverse_node" output="screen" required="true">
    <rosparam command="load" file="$(arg config)"/>
    <param name="variant" value="$(arg variant)"/>
    <param name="model_file" value="$(arg model)"/>
    <param name="steps_per_waypoint" value="$(arg steps_per_waypoint)"/>
  </node>
</launch>

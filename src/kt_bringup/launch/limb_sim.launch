<!-- The simulated limb: loads the URDF as robot_description and the limb's parameters, starts limb_sim_node.
     Topics: kt/tendon_command (in, kt_msgs/TendonForces), kt/limb_state (kt_msgs/LimbState), kt/tip_pose
     (geometry_msgs/PoseStamped), kt/markers (visualization_msgs/MarkerArray), tf world -> limb_base -> limb_tip.
     Parameters: the limb file `limb` (model and solver; kt_cosserat_sim/docs/limb_file.md) as the text ~limb_yaml,
     then the node's own `config` (rate, frames, markers, sensor-like outputs) into the node's private namespace.
     Example: roslaunch kt_bringup limb_sim.launch [limb:=my_limb.yaml] [respawn:=true]
              rostopic pub -1 /kt/tendon_command kt_msgs/TendonForces '{tension: [5, 0, 0, 0]}' -->
<launch>
  <arg name="limb" default="$(find kt_bringup)/config/limb.yaml" doc="limb file: the limb model and its solver"/>
  <arg name="config" default="$(find kt_bringup)/config/limb_sim.yaml"
       doc="YAML of limb_sim_node's own parameters (rate, frames, markers, mocap, tendon_states)"/>
  <arg name="urdf" default="$(find kt_bringup)/urdf/limb.urdf" doc="URDF of the mount and nominal shape"/>
  <arg name="respawn" default="false"
       doc="restart limb_sim_node whenever it exits (a crash, rosnode kill); the limb restarts at rest and takes the latched /kt/tendon_command"/>
  <arg name="required" default="$(eval not respawn)"
       doc="end the launch when limb_sim_node exits (e.g. on a bad parameter); default: true unless respawn"/>

  <param name="robot_description" textfile="$(arg urdf)"/>
  <node pkg="kt_cosserat_sim" type="limb_sim_node" name="limb_sim_node" output="screen" required="$(arg required)"
        respawn="$(arg respawn)">
    <!-- The limb file's text, read by the node with the tools' reader (a rosparam load would drop the first of two
         sections of one name, where kt_forward refuses the file) -->
    <param name="limb_yaml" type="str" textfile="$(arg limb)"/>
    <rosparam command="load" file="$(arg config)"/>
  </node>
</launch>

<!-- rviz with the limb's display config: the rod, tendons and tip (kt/markers), the inverse node's goal and achieved
     tip trail (kt/ik_markers), tf and a floor grid, in the world frame. Start the limb first (limb_sim.launch or
     demo.launch). Example: roslaunch kt_bringup rviz.launch -->
<launch>
  <arg name="config" default="$(find kt_bringup)/config/limb.rviz" doc="rviz display config"/>
  <node pkg="rviz" type="rviz" name="rviz" args="-d $(arg config)" output="screen"/>
</launch>

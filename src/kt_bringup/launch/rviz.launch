<!-- rviz with the limb's display config: the URDF (RobotModel of robot_description: mount plate, nominal shape, tip
     disc), the rod, tendons and tip (kt/markers), the inverse node's goal and achieved tip trail (kt/ik_markers), the
     trajectory's goals (kt/goal_markers), tf and a floor grid, in the world frame. Start the limb first
     (limb_sim.launch, bringup.launch or demo.launch). Every name in config/limb.rviz is relative: included in a
     limb's namespace (<group ns="left">) it shows that limb.
     clicked_goals:=true sends the points of rviz's Publish Point tool ("Publish Point" in the toolbar: a click on a
     surface, e.g. the limb's markers, in the fixed frame world) to kt/goal through clicked_goal_relay; the inverse
     node takes them as any goal (tf to its base frame, kt/ik_result). start_rviz:=false starts the relay alone (a
     limb whose points come from an rviz elsewhere, launch/two_limbs.launch).
     Example: roslaunch kt_bringup rviz.launch [clicked_goals:=true] -->
<launch>
  <arg name="config" default="$(find kt_bringup)/config/limb.rviz" doc="rviz display config"/>
  <arg name="clicked_goals" default="false" doc="points of rviz's Publish Point tool (clicked_point) become goals (kt/goal)"/>
  <arg name="start_rviz" default="true" doc="start rviz; false: only the clicked_point relay (with clicked_goals)"/>
  <node if="$(arg start_rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(arg config)" output="screen"/>
  <node if="$(arg clicked_goals)" pkg="kt_bringup" type="clicked_goal_relay" name="clicked_goal_relay" output="screen"/>
</launch>

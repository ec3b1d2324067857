<!-- Nodelets of kt_cosserat_sim (exported in package.xml; kt_bringup/launch/bringup_nodelet.launch loads it). -->
<library path="lib/libkt_limb_sim_nodelet">
  <class name="kt_cosserat_sim/LimbSimNodelet" type="kt_cosserat_sim::limb_sim::LimbSimNodelet"
         base_class_type="nodelet::Nodelet">
    <description>limb_sim_node (tendon commands in, limb state out) as a nodelet; parameters as the node's.</description>
  </class>
</library>

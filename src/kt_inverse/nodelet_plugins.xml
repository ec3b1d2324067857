<!-- Nodelets of kt_inverse (exported in package.xml; kt_bringup/launch/bringup_nodelet.launch loads them). -->
<library path="lib/libkt_inverse_nodelets">
  <class name="kt_inverse/InverseNodelet" type="kt_inverse::inverse_node::InverseNodelet"
         base_class_type="nodelet::Nodelet">
    <description>kt_inverse_node (goals in, tendon commands out) as a nodelet; parameters as the node's.</description>
  </class>
  <class name="kt_inverse/LatencyNodelet" type="kt_inverse::latency::LatencyNodelet"
         base_class_type="nodelet::Nodelet">
    <description>kt_inverse_latency inside the manager: goal to command latency without TCP.</description>
  </class>
</library>

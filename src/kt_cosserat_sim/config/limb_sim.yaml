# limb_sim_node's own parameters (kt_cosserat_sim): its rate, frames and markers, loaded into its private namespace
# by launch/limb_sim.launch (config:=FILE) after the limb file (limb:=FILE, config/limb.yaml). The values are the
# node's defaults (test/test_limb_yaml.py checks them against `limb_sim_node --print-defaults`).

publish_rate: 20.0           # Hz at which the last state, tip pose and tf are republished; 0: only on commands

world_frame: world           # frames of the URDF: the mount's parent ...
base_frame: limb_base        # ... the base section (frame of LimbState, tip_pose and markers) ...
tip_frame: limb_tip          # ... and the tip (tf child of base_frame)

markers:
  tube_sides: 16             # vertices around each ring of the rviz tube (/kt/markers)

# Sensor-like outputs for the real-limb path (kt_bringup/docs/real_limb.md), off by default: what a motion-capture
# system and load cells on a real limb would publish, for limb_state_assembler (kt_bringup's launch/real_limb.launch).
mocap:
  enabled: false             # publish kt/mocap/tip (geometry_msgs/PoseStamped): the marker's pose, stamped when taken
  rate: 100.0                # Hz, samples per second
  noise_std: 0.0             # m, standard deviation of the Gaussian noise on each axis of `frame`
  delay: 0.0                 # s from a sample's stamp to its publication, rounded to whole periods 1/rate
  seed: 0                    # of the noise generator (a run is reproducible)
  frame: ""                  # frame of the pose: "" (world_frame), world_frame or base_frame
  marker_offset: [0.0, 0.0, 0.0]  # m, the marker's position in tip_frame (the assembler's tip_offset is minus it)
tendon_states:
  enabled: false             # publish kt/tendon_states (JointState of the URDF's tendon joints, effort = tension N)
  rate: 100.0                # Hz

# The tendons as joints for the tools that plot and record joints (rqt_plot, PlotJuggler, rosbag), on by default.
joint_states:
  enabled: true              # publish joint_states (JointState: the URDF's tendon joints, effort = applied tension N)

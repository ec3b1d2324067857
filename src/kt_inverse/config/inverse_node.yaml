# Parameters of kt_inverse_node (kt_inverse), loaded into its private namespace by launch/inverse_node.launch (and so
# by kt_bringup's bringup.launch, which includes it). Every key is at the node's default: a key left out keeps it.
# Unknown keys are reported at start-up (typos); a key of the wrong type, an unknown variant, an unreadable model
# file or a value out of range stops the node. SI units.

variant: stream            # stream (KT-stream, ALiBi; kt_inverse's default) | window (the paper's KT) | ffnn (baseline)
model_file: ""             # weights file (.ktw) or a shipped model's name (kt_inverse/models/README.md), run with
                           # the variant it holds; "" = the shipped model of the variant above
steps_per_waypoint: 1      # model steps per waypoint (the paper: 1); more repeat the step from the measured state
tolerance: 0.002           # m; with steps left, a waypoint ends once the measured tip is this close to it
max_tension: 10.0          # N; every commanded tension is clamped into [0, max_tension]
goal_queue_size: 16        # requests (a goal, or a whole goal_path) waiting while one runs; when full the newest win
                           # (the oldest queued request is dropped whole)
max_path_poses: 10000      # poses of one goal_path (1 to 1000000); a longer path is refused whole (a kt/ik_result REJECTED)
trail_length: 200          # measured tips in the "tip_trail" marker on /kt/ik_markers
base_frame: limb_base      # frame of the model, the commands and the markers; goals are transformed into it
tf_timeout: 0.0            # s a goal's tf lookup may wait (0 to 0.1): it runs in the subscriber callback
command_match_tolerance: 1.0e-6  # N: a limb state answers a command when it reports the commanded tensions this closely
state_timeout: 1.0         # s: after this, any newer limb state answers the command (a limb reporting measured tensions)
average_samples: 1         # limb states answering a command whose per-coordinate median judges it: >1 for a noisy tip
settle_time: 0.0           # s after a command before the states answering it count (a real limb's motion to decay)
max_goal_distance: 1.2     # m from base_frame's origin (twice the limb's 0.6 m): farther goals are rejected before the model
# Exact inverse kinematics (kt_inverse/src/node/closed_loop_ik.hpp, docs/exact_ik.md): the learned model's answer is
# only the warm start; it is refined on the IK model below until the model's tip reaches the goal (or, for a goal
# no tensions reach, the nearest reachable tip), then corrected from the measured tip while steps remain, so
# steps_per_waypoint counts the refined command plus the correction steps. Every waypoint's outcome goes to
# kt/ik_result (kt_msgs/IkResult); /diagnostics says WARN with the reason when the last goal was unreachable or
# not reached.
refine: true               # false: the learned model's raw output (the paper's), no correction
redundancy: min_tension    # min_tension (least total tension) | min_change (closest to the last command) | pretension
pretension: 0.0            # N, the co-contraction level of each pair with redundancy: pretension (0 to max_tension)
reach_tolerance: 5.0e-5    # m, a goal this close to the model's reachable tips counts as reachable (0 to 0.001)
feedback:
  gain: 1.0                # fraction of each correction step taken, (0, 1]
  max_step: 1.0            # N, largest change of the pair differences (T1 - T3, T2 - T4) per correction step
maneuvers: true            # with tendon friction: approach maneuvers (several commands per goal); false: single ones
maneuver_experience: ""    # solved maneuvers to start from: "" the shipped ones of the IK model's limb, "none", or a file
# model: the IK model, the limb as this node believes it is: a limb file (kt_cosserat_sim/docs/limb_file.md; keys
# geometry/..., material/..., environment/..., axial_law, max_tension >= the max_tension above, solver/... with
# method two_stage). Absent keys keep the library's defaults, which are kt_cosserat_sim's config/limb.yaml's;
# bringup.launch's limb:=<file> loads a limb file there (and into the simulated limb), ik_model:=<file> there only, e.g. a limb
# with another Young's modulus to set up a model mismatch.

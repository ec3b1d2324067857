# Parameters of kt_inverse_node (kt_inverse), loaded into its private namespace by launch/bringup.launch. Every key
# is at the node's default: a key left out keeps it. Unknown keys are reported at start-up (typos); a key of the
# wrong type, an unknown variant, an unreadable model file or a value out of range stops the node. SI units.

variant: stream            # stream (KT-stream, ALiBi; kt_inverse's default) | window (the paper's KT) | ffnn (baseline)
model_file: ""             # weights file (.ktw); "" = the shipped model of the variant, kt_inverse/models/
steps_per_waypoint: 1      # model steps per waypoint (the paper: 1); more repeat the step from the measured state
tolerance: 0.002           # m; with steps left, a waypoint ends once the measured tip is this close to it
max_tension: 10.0          # N; every commanded tension is clamped into [0, max_tension]
goal_queue_size: 16        # waypoints waiting while one runs; when full the newest win (the oldest is dropped)
trail_length: 200          # measured tips in the "tip_trail" marker on /kt/ik_markers
base_frame: limb_base      # frame of the model, the commands and the markers; goals are transformed into it
tf_timeout: 0.0            # s a goal's tf lookup may wait (0 to 0.1): it runs in the subscriber callback
command_match_tolerance: 1.0e-6  # N: a limb state answers a command when it reports the commanded tensions this closely
state_timeout: 1.0         # s: after this, any newer limb state answers the command (a limb reporting measured tensions)
max_goal_distance: 1.2     # m from base_frame's origin (twice the limb's 0.6 m): farther goals are rejected before the model

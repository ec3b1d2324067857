# The outcome of one waypoint of kt_inverse_node (published on kt/ik_result when the waypoint ends, or once for a
# goal_path refused whole), in header.frame_id (the node's base_frame, limb_base). header.stamp is the goal's stamp,
# as in its commands. SI units.
uint8 REACHED=0       # the measured tip is within the node's tolerance of the goal
uint8 NOT_REACHED=1   # the model reaches the goal, the measured tip did not within the correction steps
uint8 UNREACHABLE=2   # no tensions within the limits reach the goal on the model: it was driven to the nearest tip
uint8 FAILED=3        # the model step failed (see message); the waypoint was abandoned
uint8 REJECTED=4      # a goal_path refused whole before any command (see message: too many poses, a bad pose, no
                      # transform, no limb state yet), a kt/goal or ReachTip goal before the first limb state, or a
                      # ReachTip goal refused; header.stamp is the request's, goal and the tips are NaN, steps 0
uint8 PREEMPTED=5     # a ReachTip goal cancelled or preempted (kt_inverse_node's action, inverse_node.md)

std_msgs/Header header
geometry_msgs/Point goal          # the goal, m
bool refined                      # false: ~refine is off, the model side is not computed (reachable false,
                                  # model_tip and nearest_distance NaN)
bool reachable                    # the IK model reaches the goal within the tension limits, to within the node's
                                  # ~reach_tolerance (default 5e-5 m, the model's accuracy)
geometry_msgs/Point model_tip     # the model's tip for the last command, m (the nearest reachable tip when unreachable)
float64 nearest_distance          # m, the smallest |model tip - goal| of the goal's commands, reported either way:
                                  # at most ~reach_tolerance when reachable, the distance to the nearest reachable
                                  # tip otherwise
geometry_msgs/Point measured_tip  # the tip measured after the last command, m
float64 error                     # m, |measured_tip - goal|
float64[4] tension                # the last command, N
int32 steps                       # commands sent for this goal, an approach maneuver's included (1: no correction)
bool maneuver                     # an approach maneuver was needed (tendon friction: several commands, e.g. release
                                  # to rest, pull past, release onto the goal; inverse_node.md)
int32 maneuvers                   # approach maneuvers planned for this goal (the first plan's and the corrections')
uint8 status                      # REACHED, NOT_REACHED, UNREACHABLE, FAILED, REJECTED or PREEMPTED
string message                    # the reason, for anything but REACHED

# Steady-state shape of the limb for the applied tendon tensions, in header.frame_id (limb_base).
std_msgs/Header header
float64[4] tension              # applied tendon tensions, N
geometry_msgs/Pose tip_pose     # backbone end p(L) and the section frame there (x along the rod axis)
geometry_msgs/Point[] backbone  # backbone nodes p(s_k), base to tip, m
bool converged                  # false: the last solve failed and the shape is the last good one
int32 iterations                # solver iterations of the last solve
float64 residual                # equilibrium residual of the last solve, N m
string message                  # why the last solve failed; empty when converged

# waypoint_player's trajectory (SI units, goals in limb_base). The default circle is reachable: the limb's tips form
# a surface of revolution about +x (the hanging limb cannot shorten), and on_shell moves each point's x onto it, so
# the circle of radius 0.12 m about the axis runs at x = 0.574 m (kt_ik --variant ffnn: 4 mm mean error).
shape: circle
rate: 2.0            # goals per second
frame: limb_base
centre: [0.55, 0.0, 0.0]   # m; with on_shell the x of each point comes from the shell
radius: 0.12         # m
plane: yz
on_shell: true
count: 24            # points per pass
seed: 1              # shape random
loops: 0             # 0: forever

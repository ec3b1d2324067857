# Tendon tension command or measurement for the four-tendon limb.
# tension[i] is the tension of tendon i+1 in newtons (tendon 1 on +y, 2 on +z, 3 on -y, 4 on -z of limb_base).
std_msgs/Header header
float64[4] tension

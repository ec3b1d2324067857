# Parameters of limb_sim_node (kt_cosserat_sim), loaded into its private namespace by launch/limb_sim.launch.
# SI units throughout (REP-103). The values are the specification of the limb (issue 2, "The limb model") and equal
# the library's defaults (test/test_limb_yaml.py checks it against `rosrun kt_cosserat_sim limb_sim_node
# --print-defaults`): a key left out keeps that default. Unknown keys are reported at start-up (typos), a key of
# the wrong type stops the node. Numbers in exponent form need a dot and a signed exponent (7.0e+4): YAML 1.1
# reads 70e3 as a string.
#
# The mount and the nominal shape are in urdf/limb.urdf (robot_description); geometry/length must equal the URDF's
# nominal length.

geometry:
  length: 0.6                # L, nominal length of the rod, m
  base_diameter: 0.060       # diameter of the circular cross-section at the base (s = 0), m
  tip_diameter: 0.020        # diameter at the tip (s = L), m; linear taper in between
  tendon_offset_base: 0.020  # radial offset of every tendon from the centreline at the base, m
  tendon_offset_tip: 0.00325 # radial offset at the tip disc, m; linear in between
  # angle of tendon i about the rod axis from +y of limb_base, rad: tendon 1 on +y, 2 on +z, 3 on -y, 4 on -z
  tendon_angles: [0.0, 1.5707963267948966, 3.141592653589793, 4.712388980384690]

material:
  youngs_modulus: 70000.0    # E, Pa (70 kPa silicone)
  poisson_ratio: 0.5         # nu, dimensionless; shear modulus G = E / (2 (1 + nu)) = E / 3
  density: 1070.0            # rho, kg/m^3

environment:
  fluid_density: 1000.0      # rho_fluid of the surrounding medium, kg/m^3 (fresh water; 0: no buoyancy)
  gravity: 9.81              # g, m/s^2; 0 switches gravity (and buoyancy) off
  gravity_direction: [1.0, 0.0, 0.0]  # direction of gravity in limb_base (unit-less, normalised): the limb hangs

axial_law: inextensible      # inextensible (epsilon_3 = 0, the paper's) or extensible (E A epsilon_3 = n_3)
max_tension: 10.0            # largest tendon tension, N; commands above it are clamped with a warning

solver:
  method: two_stage          # two_stage (the paper's scheme) or shooting (Rucker & Webster, verification path)
  nodes: 25                  # backbone nodes from base to tip, both included
  tolerance: 1.0e-9          # equilibrium residual at which the gravity iteration stops, N m
  max_iterations: 200        # outer iterations of the gravity fixed point
  min_stretch: 0.1           # smallest admissible 1 + epsilon_3 of the extensible law, dimensionless

publish_rate: 20.0           # Hz at which the last state, tip pose and tf are republished; 0: only on commands

world_frame: world           # frames of the URDF: the mount's parent ...
base_frame: limb_base        # ... the base section (frame of LimbState, tip_pose and markers) ...
tip_frame: limb_tip          # ... and the tip (tf child of base_frame)

markers:
  tube_sides: 16             # vertices around each ring of the rviz tube (/kt/markers)

# Sensor-like outputs for the real-limb path (kt_bringup/docs/real_limb.md), off by default: what a motion-capture
# system and load cells on a real limb would publish, for limb_state_assembler (launch/real_limb.launch).
mocap:
  enabled: false             # publish kt/mocap/tip (geometry_msgs/PoseStamped): the marker's pose, stamped when taken
  rate: 100.0                # Hz, samples per second
  noise_std: 0.0             # m, standard deviation of the Gaussian noise on each axis of `frame`
  delay: 0.0                 # s from a sample's stamp to its publication, rounded to whole periods 1/rate
  seed: 0                    # of the noise generator (a run is reproducible)
  frame: ""                  # frame of the pose: "" (world_frame), world_frame or base_frame
  marker_offset: [0.0, 0.0, 0.0]  # m, the marker's position in tip_frame (the assembler's tip_offset is minus it)
tendon_states:
  enabled: false             # publish kt/tendon_states (sensor_msgs/JointState tendon1..4, effort = applied tension N)
  rate: 100.0                # Hz

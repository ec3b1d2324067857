# The limb file of the shipped limb: the limb model and its solver, read by every tool (--limb FILE: kt_forward,
# kt_dataset, kt_ik, kt_evaluate, kt_calibrate) and loaded as parameters by limb_sim_node (~) and kt_inverse_node
# (~model/) through launch/limb_sim.launch and launch/bringup.launch (limb:=FILE). Every field, its symbol, SI unit,
# default and valid range: kt_cosserat_sim/docs/limb_file.md. The values are the specification of the limb
# (kt_cosserat_sim/docs/limb_model.md) and equal the library's defaults (test/test_limb_yaml.py and test_limb_file check
# it): a key left out keeps that default. An unknown key or a value of the wrong type stops the tools and the
# nodes. Numbers as rosparam (YAML 1.1) reads them: exponent forms need a dot and a signed exponent (7.0e+4;
# 70e3 is a string); deg(90) and rad(pi/2) are angles.
#
# The mount (where limb_base is in world) is in urdf/limb.urdf, not here (docs/limb_file.md, "The mount");
# geometry/length must equal the URDF's nominal length. The node's own settings (rate, frames, markers) are in
# config/limb_sim.yaml.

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

material:
  youngs_modulus: 87500.0
geometry:
  tendon_angles: [0.0, deg(90), rad(pi), !degrees 270]
solver:
  method: shooting
  nodes: 0x19

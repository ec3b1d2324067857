geometry: {length: 0.6, base_diameter: 6.0e-2}
axial_law: extensible
environment:
  gravity: 0
  gravity_direction: [0, 0, 1]

material:
  youngs_modulus: 70e3

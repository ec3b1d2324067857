# A limb file (kt_cosserat_sim/docs/limb_file.md) of a limb that differs from the shipped one: its silicone is 20 %
# stiffer (Young's modulus 84 kPa instead of 70 kPa); every other key is left out and keeps the shipped limb's value.
# launch/real_limb.launch simulates it as the "real" limb behind a kt_inverse_node whose IK model is the shipped limb
# (config/limb.yaml), so that the closed-loop correction has a mismatch to remove (a +-20 % error in E alone moves the
# tip by 38-45 mm).
material:
  youngs_modulus: 84000.0    # E, Pa (x1.2)

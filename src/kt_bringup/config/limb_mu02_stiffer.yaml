# A limb file (kt_cosserat_sim/docs/limb_file.md) of a hysteretic limb that differs from the IK model's
# (config/limb_mu02.yaml): tendon friction 0.2 and a silicone 20 % stiffer (Young's modulus 84 kPa instead of
# 70 kPa); every other key is left out and keeps the shipped limb's value. launch/demo_friction.launch simulates it as
# the "real" limb, so that the closed loop has a mismatch to remove on top of the hysteresis.
material:
  youngs_modulus: 84000.0    # E, Pa (x1.2)
tendon_friction: 0.2         # mu of the capstan law, in [0, 1]

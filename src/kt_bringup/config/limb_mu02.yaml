# A limb file (kt_cosserat_sim/docs/limb_file.md) of a hysteretic limb: the shipped limb with tendon friction 0.2
# (the capstan law's mu; the shipped limb is frictionless); every other key is left out and keeps the shipped limb's
# value. launch/demo_friction.launch runs it as the simulated limb and as the IK model, with the shipped models
# trained on friction data at this mu (kt_inverse/models/README.md, *_mixture_mu02).
tendon_friction: 0.2         # mu of the capstan law, in [0, 1]

# Sect. 6 of Djoudi & Chevallereau: the simulated robot is heavier than the controller's model.
# Merged over the packaged paper.yaml (copwalk simulate configs/paper-model-error.yaml).
# Mass errors +10 % thighs, +30 % shanks, +50 % trunk; trunk inertia +30 % (the paper); the thigh
# and shank inertias (about their joints) are scaled with their masses, +10 % and +30 % (the paper
# says the inertias change "consequently" but gives only the trunk's).
plant_error:
  torso: {mass: 0.5, inertia: 0.3}
  thigh: {mass: 0.1, inertia: 0.1}
  shank: {mass: 0.3, inertia: 0.3}

# Sweep 3 (paper Sect. 6 and the robustness claim of Sect. 7): the simulated robot's masses differ
# from the controller's model. Base: the paper's errors (thighs +10 % mass and inertia, trunk inertia
# +30 %); axes: trunk mass error x shank error (mass and inertia scaled together, a uniformly heavier
# or lighter shank) for both control laws. The paper's case (trunk +50 %, shanks +30 %) is the cell
# (law, 0.5, 0.3). Each cell: 20 full-order steps from the paper's start (speed_factor 1.6), giving the
# final sdot_k(1) (the cycle actually reached) and the CoP range of the run.
name: model-error
description: both laws, trunk mass error x shank mass (and inertia) error, 20 full-order steps
base:
  plant_error:
    torso: {mass: 0.5, inertia: 0.3}
    thigh: {mass: 0.1, inertia: 0.1}
    shank: {mass: 0.3, inertia: 0.3}
analysis: simulate
steps: 20
axes:
  - key: control.law
    values: [1, 2]
  - key: plant_error.torso.mass
    linspace: [-0.3, 0.6, 10]
  - key: [plant_error.shank.mass, plant_error.shank.inertia]
    linspace: [-0.3, 0.3, 7]
combine: product

# Sweep 1 (paper Sect. 7, first and third claims): the linear CoP profile l^d(s) of control law 1.
# Each cell is the Poincare analysis of the zero dynamics (fixed point sdot_c(1), slope Delta, basin,
# mean speed, "cycle" / "no_cycle" / "no_step") for l^d going from cop.start at s = 0 to cop.end at
# s = 1. The foot spans [-0.06, 0.20] m; the paper's profile is -0.06 -> 0.18 m (cell start[0], end[24]).
# Cells with start + end = 0.12 m share the paper's mean CoP and differ only in the variation of l^d.
name: cop-profile
description: law 1, linear l^d(s) from cop.start to cop.end over the whole foot
base: ../paper.yaml
analysis: poincare
axes:
  - key: cop.start
    linspace: [-0.06, 0.20, 27]     # every 0.01 m
  - key: cop.end
    linspace: [-0.06, 0.20, 27]
combine: product

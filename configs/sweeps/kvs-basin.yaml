# Sweep 2 (paper Sects. 4, 5.3 and 7): control law 2 (CoP monitored, target sdot_c(s) = law 1's
# cycle), gain K_vs of eq. (28) x initial velocity sdot(0) = speed_factor x cyclic sdot(0). Each cell
# is a full-order simulation of 10 steps labelled converged (|sdot_k(1) - sdot_c(1)| <= 0.1 % at the
# last step), walking (all steps, not converged), or how it failed (fell_back, took_off, cop_outside,
# ...); the reduced return map's slope at the cycle is stored with each cell.
name: kvs-basin
description: law 2, K_vs x initial sdot(0), 10 full-order steps
base:
  control: {law: 2, target: cyclic}
analysis: basin
steps: 10
converged_tol: 1.0e-3
axes:
  - key: control.kvs
    logspace: [0.2, 200, 16]         # 0.2, 0.317, 0.502, ..., 2, ..., 20, ..., 200: the paper's 2 and 20 included
  - key: sim.speed_factor
    linspace: [0.2, 3.0, 29]         # every 0.1 x the cyclic sdot(0); the paper starts at 1.6
combine: product

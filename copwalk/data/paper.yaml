# copwalk configuration reproducing Djoudi & Chevallereau, Sect. 2.1, 5.1 and 5.2.
# Angles are in degrees as the paper prints them; lengths in m, masses in kg, inertias in kg m^2.
robot:
  gravity: 9.81              # m/s^2, the paper gives none
  rotor_inertia: 0.83        # hip and knee motors, adds 1/2 I_m dq_i^2 (i = 1..4)
  foot:
    height: 0.08             # h_p: ankle above the sole
    heel: 0.06               # l_min: heel at x = -0.06 m from the ankle
    toe: 0.20                # l_max: toe at x = +0.20 m
  torso:
    length: 0.625
    mass: 17.05
    com: 0.1434              # from the hip
    inertia: 1.8694          # about the hip axis
  thigh:
    length: 0.4
    mass: 6.8
    com: 0.123               # from the hip
    inertia: 0.25            # about the hip axis
  shank:
    length: 0.4
    mass: 3.2
    com: 0.163               # from the knee
    inertia: 0.10            # about the knee axis
path:
  q_end: [5.73, 185.08, 40.43, 133.33, 25.81]     # q^d(1), deg
  dq_end: [3.57, 32.60, -61.60, 0.09, 29.50]      # dq^d(1)/ds, deg per unit s
  q_mid: [19.97, 161.22, 42.51, 154.93, 17.72]    # q^d(0.5), deg
  alpha: 1.98                                      # eq. (15)
cop:
  profile: linear            # linear | piecewise_constant | table
  start: -0.06               # l^d(0), m
  end: 0.18                  # l^d(1), m
control:
  law: 1                     # 1: CoP tracked (eqs. 17-23); 2: CoP monitored (eqs. 27-31)
  kvs: 20.0                  # K_vs of eq. (28), law 2
  target: cyclic             # law 2's sdot_c(s): "cyclic" (law 1's cycle) or a constant, 1/s
  nu: 0.7                    # finite-time controller exponent, 0 < nu < 1 (eq. 19)
  epsilon: 0.05              # finite-time controller time scale, s (eq. 18)
plant_error:                 # relative errors of the simulated robot w.r.t. the controller's model
  torso: {mass: 0.0, inertia: 0.0}
  thigh: {mass: 0.0, inertia: 0.0}
  shank: {mass: 0.0, inertia: 0.0}
sim:
  steps: 20
  speed_factor: 1.6          # initial sdot(0) = factor x cyclic sdot(0) (paper: 60 % above)
  joint_offset: [0.0, 0.0, 0.0, 0.0, 0.0]     # initial q - q^d(0), deg
  velocity_error: [0.0, 0.0, 0.0, 0.0, 0.0]   # initial dq - dq^d(0), deg/s
  rtol: 1.0e-9
  atol: 1.0e-9
  max_time: 30.0             # s of simulated time before giving up
analysis:
  grid: 500                  # s intervals of the zero-dynamics tables (RK4 in s; docs/paper-comparison.md: grid convergence)
  phase_curves: 15           # number of phase-plane curves stored
  map_samples: 200           # return-map samples across the basin
optimize:                    # copwalk optimize (docs/optimize.md): gait design on the reduced model
  objective: torque          # torque: J = (1/d) int |Gamma|^2 dt; basin: widest law-1 basin in sdot_k(1); basin_ratio: largest basin_max/basin_min; slope: smallest |Delta|; gsn: smallest gait sensitivity norm
  free: [path.q_end, path.dq_end, path.q_mid, path.alpha]   # decision variables (whole keys or items, path.q_end[2])
  speed: null                # required mean speed, m/s (null: the starting gait's own)
  speed_tol: 0.005           # m/s
  clearance: 0.05            # swing foot above 0.05 sin(pi s), m (paper Sect. 5.1)
  torque_limit: 150.0        # |Gamma_i| <= this, N m
  rz_margin: 20.0            # R_z >= this along the step, N
  mu: 0.7                    # |R_x / R_z| <= mu along the step and at the impact
  rho_max: 0.95              # |Delta| of the cyclic gait at most this
  j_max: null                # J bound when the objective is another one, N^2 m s (null: none)
  gsn_max: null              # gait sensitivity norm bound (reduced cycle, per m of CoP offset) when not the objective
  basin_width_min: null      # law 1: basin width in sdot_k(1) at least this, 1/s (null: none)
  max_change: 20.0           # deg: each free angle of q^d(1), q^d(1/2) within this of its start (no joint limits in the model)
  grid: 200                  # s intervals inside the optimisation (the optimum is re-analysed on analysis.grid)
  max_iter: 300              # SLSQP iterations per start
  starts: 1                  # the config's gait, then starts - 1 random perturbations of it
  perturb: 2.0               # deg, size of those perturbations on every free angle
  seed: 0

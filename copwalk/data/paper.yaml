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

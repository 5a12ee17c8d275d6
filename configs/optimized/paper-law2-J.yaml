# written by copwalk optimize from configs/optimized/paper-J.yaml
robot:
  gravity: 9.81
  rotor_inertia: 0.83
  foot: {height: 0.08, heel: 0.06, toe: 0.2}
  torso: {length: 0.625, mass: 17.05, com: 0.1434, inertia: 1.8694}
  thigh: {length: 0.4, mass: 6.8, com: 0.123, inertia: 0.25}
  shank: {length: 0.4, mass: 3.2, com: 0.163, inertia: 0.1}
path:
  q_end: [6.78554467580155, 165.30873055370188, 17.730530710587225, 118.98051074039509, 24.620405171805743]
  dq_end: [57.99013152632432, 42.948257074148195, -124.35877580005028, 18.435262534064684, 88.24844899436954]
  q_mid: [4.577625703846074, 142.43564895509766, 39.468416220311646, 140.45644752957145, 1.5322345624547047]
  alpha: 1.0871062301827477
cop:
  profile: linear
  start: -0.038773363962182936
  end: -0.05999999999999997
  breakpoints: []
  values: []
  s: []
  l: []
control: {law: 2, kvs: 5.0, target: 2.0539103722140184, nu: 0.7, epsilon: 0.05}
plant_error:
  torso: {mass: 0.0, inertia: 0.0}
  thigh: {mass: 0.0, inertia: 0.0}
  shank: {mass: 0.0, inertia: 0.0}
sim:
  steps: 20
  speed_factor: 1.6
  joint_offset: [0.0, 0.0, 0.0, 0.0, 0.0]
  velocity_error: [0.0, 0.0, 0.0, 0.0, 0.0]
  rtol: 1.0e-09
  atol: 1.0e-09
  max_time: 30.0
analysis: {grid: 500, phase_curves: 15, map_samples: 200}
optimize:
  objective: torque
  free: [path.q_end, path.dq_end, path.q_mid, path.alpha, control.target]
  speed: null
  speed_tol: 0.005
  clearance: 0.05
  torque_limit: 150.0
  rz_margin: 20.0
  mu: 0.7
  rho_max: 0.95
  j_max: null
  gsn_max: null
  basin_width_min: null
  max_change: 20.0
  grid: 200
  max_iter: 300
  starts: 1
  perturb: 2.0
  seed: 0

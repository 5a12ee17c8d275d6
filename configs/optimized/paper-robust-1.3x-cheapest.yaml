# written by copwalk optimize from configs/optimized/paper-robust.yaml
robot:
  gravity: 9.81
  rotor_inertia: 0.83
  foot: {height: 0.08, heel: 0.06, toe: 0.2}
  torso: {length: 0.625, mass: 17.05, com: 0.1434, inertia: 1.8694}
  thigh: {length: 0.4, mass: 6.8, com: 0.123, inertia: 0.25}
  shank: {length: 0.4, mass: 3.2, com: 0.163, inertia: 0.1}
path:
  q_end: [-6.665212608245756, 172.06833890615027, 19.926110392534277, 113.27853704529109, 20.34631870275614]
  dq_end: [25.740054025374075, 15.59290866711693, -49.34371515151979, 20.41667245362907, 38.92467795569651]
  q_mid: [-3.987434372345625, 147.56799280351981, 41.51375294836852, 122.8354718532279, 0.4729400015180435]
  alpha: 3.9999999999999964
cop:
  profile: linear
  start: -0.059999999999998534
  end: -0.059999999999999734
  breakpoints: []
  values: []
  s: []
  l: []
control: {law: 1, kvs: 20.0, target: cyclic, nu: 0.7, epsilon: 0.05}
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
  free: [path.q_end, path.dq_end, path.q_mid, path.alpha, cop.start, cop.end]
  speed: null
  speed_tol: 0.005
  clearance: 0.05
  torque_limit: 150.0
  rz_margin: 20.0
  mu: 0.7
  rho_max: 0.95
  j_max: null
  gsn_max: null
  basin_width_min: 7.2345
  max_change: 20.0
  grid: 200
  max_iter: 300
  starts: 8
  perturb: 5.0
  seed: 0

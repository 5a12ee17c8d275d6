# written by copwalk optimize from configs/optimized/paper-J.yaml
robot:
  gravity: 9.81
  rotor_inertia: 0.83
  foot: {height: 0.08, heel: 0.06, toe: 0.2}
  torso: {length: 0.625, mass: 17.05, com: 0.1434, inertia: 1.8694}
  thigh: {length: 0.4, mass: 6.8, com: 0.123, inertia: 0.25}
  shank: {length: 0.4, mass: 3.2, com: 0.163, inertia: 0.1}
path:
  q_end: [-4.766798167773623, 172.4207698463726, 19.736607683118596, 115.35958066821212, 21.00637877247406]
  dq_end: [25.35780974016255, 17.73691327677983, -52.568701162382425, 20.314912968641906, 40.00006867960117]
  q_mid: [-2.837177395847794, 148.54007800423184, 41.25083923321537, 125.01172991454283, 1.148970204008922]
  alpha: 3.801506085705193
cop:
  profile: linear
  start: -0.059999999999979986
  end: -0.06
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
  objective: basin
  free: [path.q_end, path.dq_end, path.q_mid, path.alpha, cop.start, cop.end]
  speed: null
  speed_tol: 0.005
  clearance: 0.05
  torque_limit: 150.0
  rz_margin: 20.0
  mu: 0.7
  rho_max: 0.95
  j_max: 1256.69
  gsn_max: null
  basin_width_min: null
  max_change: 20.0
  grid: 200
  max_iter: 300
  starts: 4
  perturb: 3.0
  seed: 0

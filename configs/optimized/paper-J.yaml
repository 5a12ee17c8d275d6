# written by copwalk optimize from <packaged paper.yaml>
robot:
  gravity: 9.81
  rotor_inertia: 0.83
  foot: {height: 0.08, heel: 0.06, toe: 0.2}
  torso: {length: 0.625, mass: 17.05, com: 0.1434, inertia: 1.8694}
  thigh: {length: 0.4, mass: 6.8, com: 0.123, inertia: 0.25}
  shank: {length: 0.4, mass: 3.2, com: 0.163, inertia: 0.1}
path:
  q_end: [7.1916195494709445, 168.74188636156126, 20.43, 121.74098405486902, 24.88815283880028]
  dq_end: [51.55045084684871, 42.09804347257125, -122.81863076124534, 8.783592191359828, 82.72854735275499]
  q_mid: [6.787756926782491, 145.77349887558682, 38.23134927275549, 144.9348787524175, 3.526466637249955]
  alpha: 1.192729928278679
cop:
  profile: linear
  start: -0.03877716762720125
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
  max_change: 20.0
  grid: 200
  max_iter: 300
  starts: 1
  perturb: 2.0
  seed: 0

# written by copwalk optimize from <packaged paper.yaml>
robot:
  gravity: 9.81
  rotor_inertia: 0.83
  foot: {height: 0.08, heel: 0.06, toe: 0.2}
  torso: {length: 0.625, mass: 17.05, com: 0.1434, inertia: 1.8694}
  thigh: {length: 0.4, mass: 6.8, com: 0.123, inertia: 0.25}
  shank: {length: 0.4, mass: 3.2, com: 0.163, inertia: 0.1}
path:
  q_end: [7.190705532885847, 168.7418361537379, 20.43, 121.74033906858273, 24.887799658829998]
  dq_end: [51.5201387346365, 42.066646938108306, -122.7352783573069, 8.77972198453874, 82.6740494215679]
  q_mid: [6.78348757469011, 145.78032093848304, 38.23674591919381, 144.92219688484928, 3.5294947669207204]
  alpha: 1.1942098397517233
cop:
  profile: linear
  start: -0.03877989298572888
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
  max_iter: 400
  starts: 1
  perturb: 2.0
  seed: 0

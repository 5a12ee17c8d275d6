# written by copwalk optimize from <packaged paper.yaml>
robot:
  gravity: 9.81
  rotor_inertia: 0.83
  foot: {height: 0.08, heel: 0.06, toe: 0.2}
  torso: {length: 0.625, mass: 17.05, com: 0.1434, inertia: 1.8694}
  thigh: {length: 0.4, mass: 6.8, com: 0.123, inertia: 0.25}
  shank: {length: 0.4, mass: 3.2, com: 0.163, inertia: 0.1}
path:
  q_end: [7.0347431339408795, 167.1714842542528, 20.43, 119.82865009467969, 24.940280637872622]
  dq_end: [50.10170328557229, 40.99900382922038, -119.3856467188879, 10.869775429140484, 80.27537712708879]
  q_mid: [6.702758635656682, 144.1910779998301, 39.37738188368232, 142.54803254642238, 3.585426149698259]
  alpha: 1.226393507997207
cop:
  profile: linear
  start: -0.06
  end: 0.18
  breakpoints: []
  values: []
  s: []
  l: []
control: {law: 2, kvs: 2.0, target: 2.403814129319932, nu: 0.7, epsilon: 0.05}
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

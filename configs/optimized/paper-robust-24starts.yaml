# written by copwalk optimize from configs/optimized/paper-J.yaml
robot:
  gravity: 9.81
  rotor_inertia: 0.83
  foot: {height: 0.08, heel: 0.06, toe: 0.2}
  torso: {length: 0.625, mass: 17.05, com: 0.1434, inertia: 1.8694}
  thigh: {length: 0.4, mass: 6.8, com: 0.123, inertia: 0.25}
  shank: {length: 0.4, mass: 3.2, com: 0.163, inertia: 0.1}
path:
  q_end: [-4.7667773840034195, 172.4207537723821, 19.73661512909294, 115.35957522233655, 21.006388590795506]
  dq_end: [25.357704895366552, 17.73697725544252, -52.56867049708882, 20.31492101273521, 40.00000576113162]
  q_mid: [-2.8371398555139304, 148.54005003889284, 41.250836661264444, 125.01172991462, 1.1489886497528023]
  alpha: 3.8015099765206948
cop:
  profile: linear
  start: -0.06
  end: -0.05999999999979953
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
  starts: 24
  perturb: 10.0
  seed: 0

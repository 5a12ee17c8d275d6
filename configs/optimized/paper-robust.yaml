# written by copwalk optimize from configs/optimized/paper-J.yaml
robot:
  gravity: 9.81
  rotor_inertia: 0.83
  foot: {height: 0.08, heel: 0.06, toe: 0.2}
  torso: {length: 0.625, mass: 17.05, com: 0.1434, inertia: 1.8694}
  thigh: {length: 0.4, mass: 6.8, com: 0.123, inertia: 0.25}
  shank: {length: 0.4, mass: 3.2, com: 0.163, inertia: 0.1}
path:
  q_end: [-4.766807175898102, 172.4207662622153, 19.73660500842567, 115.35957197479281, 21.006374683031904]
  dq_end: [25.35780820498196, 17.736926265918754, -52.56871492267018, 20.314916461054978, 40.00007597615307]
  q_mid: [-2.8371754243791436, 148.54006775507335, 41.250837145578785, 125.01172991456295, 1.1489700608308264]
  alpha: 3.801505517075482
cop:
  profile: linear
  start: -0.059999999999994495
  end: -0.05999999999999866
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
  max_change: 20.0
  grid: 200
  max_iter: 300
  starts: 1
  perturb: 2.0
  seed: 0

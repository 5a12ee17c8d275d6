# written by copwalk optimize from configs/rabbit-point-foot.yaml
robot:
  gravity: 9.81
  rotor_inertia: 0.83
  foot: {height: 0.0, heel: 0.0, toe: 0.0}
  torso: {length: 0.625, mass: 17.05, com: 0.1434, inertia: 1.8694}
  thigh: {length: 0.4, mass: 6.8, com: 0.123, inertia: 0.25}
  shank: {length: 0.4, mass: 3.2, com: 0.163, inertia: 0.1}
path:
  q_end: [15.452677444816146, 171.2585883138332, 38.89776800931013, 121.88877828221948, 30.724396844748178]
  dq_end: [-6.5398469845141545, 50.868625742380644, -89.50410639399286, -23.94715628925007, 36.48491388032241]
  q_mid: [28.0024864320843, 146.22, 43.003745620220876, 152.1534597053892, 19.759363338781835]
  alpha: 1.4570721504713569
cop:
  profile: linear
  start: 0.0
  end: 0.0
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
  speed_factor: 1.2
  joint_offset: [0.0, 0.0, 0.0, 0.0, 0.0]
  velocity_error: [0.0, 0.0, 0.0, 0.0, 0.0]
  rtol: 1.0e-09
  atol: 1.0e-09
  max_time: 30.0
analysis: {grid: 500, phase_curves: 15, map_samples: 200}
optimize:
  objective: torque
  free: [path.q_end, path.dq_end, path.q_mid, path.alpha]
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

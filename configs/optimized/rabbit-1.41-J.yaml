# written by copwalk optimize from configs/rabbit-point-foot.yaml
robot:
  gravity: 9.81
  rotor_inertia: 0.83
  foot: {height: 0.0, heel: 0.0, toe: 0.0}
  torso: {length: 0.625, mass: 17.05, com: 0.1434, inertia: 1.8694}
  thigh: {length: 0.4, mass: 6.8, com: 0.123, inertia: 0.25}
  shank: {length: 0.4, mass: 3.2, com: 0.163, inertia: 0.1}
path:
  q_end: [15.786662268269454, 166.90721285656792, 38.42027979460127, 117.60197387377666, 30.867722604261928]
  dq_end: [-7.183080448598272, 55.77417144940443, -91.48212337255015, -22.949294038823805, 38.820230429460956]
  q_mid: [28.488620208822834, 141.22, 42.06020352573786, 148.33657756176328, 19.519739432627418]
  alpha: 1.3590063457759216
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

# written by copwalk optimize from configs/rabbit-point-foot.yaml
robot:
  gravity: 9.81
  rotor_inertia: 0.83
  foot: {height: 0.0, heel: 0.0, toe: 0.0}
  torso: {length: 0.625, mass: 17.05, com: 0.1434, inertia: 1.8694}
  thigh: {length: 0.4, mass: 6.8, com: 0.123, inertia: 0.25}
  shank: {length: 0.4, mass: 3.2, com: 0.163, inertia: 0.1}
path:
  q_end: [12.183456862183796, 165.7934988740117, 36.60125839196674, 116.42541091833424, 28.616735185938982]
  dq_end: [4.368891265051183, 47.15681657577928, -86.52391976156923, -18.402202830361446, 41.73848916702795]
  q_mid: [23.945771176086946, 141.22000000000008, 41.23405527525422, 145.11611605233617, 17.420751021955276]
  alpha: 1.4617756970142421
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

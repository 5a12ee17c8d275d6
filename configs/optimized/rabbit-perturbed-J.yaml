# written by copwalk optimize from configs/rabbit-point-foot.yaml
robot:
  gravity: 9.81
  rotor_inertia: 0.83
  foot: {height: 0.0, heel: 0.0, toe: 0.0}
  torso: {length: 0.625, mass: 17.05, com: 0.1434, inertia: 1.8694}
  thigh: {length: 0.4, mass: 6.8, com: 0.123, inertia: 0.25}
  shank: {length: 0.4, mass: 3.2, com: 0.163, inertia: 0.1}
path:
  q_end: [15.419860094939368, 171.2687595645653, 38.921094491960694, 121.88181436461605, 30.71307236027579]
  dq_end: [-6.432566987481664, 50.96407226207154, -89.630839148771, -23.72093323985532, 36.65136394160237]
  q_mid: [27.997098502725102, 146.22, 42.955387701696225, 152.16805739557572, 19.748066760792558]
  alpha: 1.4501451369057348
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

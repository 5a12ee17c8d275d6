# The worked example of docs/bezier.md, written by `python tools/hzd_example.py --write`: the point-foot
# Rabbit walking a gait designed in an HZD tool's output form (degree 6), converted to copwalk's q.
robot:
  gravity: 9.81
  rotor_inertia: 0.83
  foot: {height: 0.0, heel: 0.0, toe: 0.0}
  torso: {length: 0.625, mass: 17.05, com: 0.1434, inertia: 1.8694}
  thigh: {length: 0.4, mass: 6.8, com: 0.123, inertia: 0.25}
  shank: {length: 0.4, mass: 3.2, com: 0.163, inertia: 0.1}
path:
  bezier:
  - [40.43, 44.7715169907355, 32.3814409548195, 16.8044192838854, 7.14389237851387, 5.13500000000005, 5.73000000000005]
  - [133.33, 135.554641231239, 150.041341069826, 162.529994197631, 172.667325596841, 179.646666666667, 185.08]
  - [5.73000000000005, 5.93672555281258, 35.4462572699597, 58.9698070475302, 64.1644093967069, 50.6966666666666, 40.43]
  - [185.08, 188.941094344501, 172.941333134996, 150.295500148753, 136.348666865004, 133.315, 133.33]
  - [8.76000000000001, 16.6640918287011, 16.2023871440764, 14.1472096419427, 15.0502795225903, 19.7791666666667, 25.81]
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

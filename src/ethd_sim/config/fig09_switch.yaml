# Paper Fig. 9: switch law, finger radius correctly estimated (R_f = 7.5 mm).
name: fig09_switch
description: Switch law with the right finger radius (R_f = R_f,true = 7.5 mm)
duration: 4.5
seed: 9
controller:
  mode: switch
  finger_radius: 0.0075
finger:
  radius: 0.0075
estimator:
  method: circle_fit   # the default; the paper used the polygon
sensors:
  noise: true
# operator's target, base frame [t s, x m, y m]: approach, push 30 mm past the wall, release
trajectory:
  - [0.0, -0.030, 0.42]
  - [0.3, -0.030, 0.42]
  - [2.0, 0.045, 0.42]
  - [2.6, 0.045, 0.42]
  - [4.2, -0.030, 0.42]
scene:
  objects:
    - {id: wall, type: half_plane, point: [0.015, 0.0], normal: [-1.0, 0.0]}

# The paper's 1-D experiment scene: a wall filling x >= 0.015 m (base frame), normal towards -x.
objects:
  - {id: wall, type: half_plane, point: [0.015, 0.0], normal: [-1.0, 0.0]}

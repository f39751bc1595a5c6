name: lp1_single_box
description: >-
  LP1 (Stilman and Kuffner): a single 10 kg box blocks a 1.6 m corridor; both gaps
  beside it are 0.2 m, so the robot must push it.
frame_id: map
bounds: {x: [0.0, 6.0], y: [0.0, 1.6]}
goal: [5.3, 0.8]
robot:
  name: dingo
  start: [0.7, 0.8, 0.0]
obstacles:
  - {name: wall_south, size: [6.2, 0.1, 0.5], pose: [3.0, -0.05, 0.0], static: true, friction: 1.0}
  - {name: wall_north, size: [6.2, 0.1, 0.5], pose: [3.0, 1.65, 0.0], static: true, friction: 1.0}
  - {name: wall_west, size: [0.1, 1.6, 0.5], pose: [-0.05, 0.8, 0.0], static: true, friction: 1.0}
  - {name: wall_east, size: [0.1, 1.6, 0.5], pose: [6.05, 0.8, 0.0], static: true, friction: 1.0}
  - {name: box, size: [0.6, 1.2, 0.5], pose: [3.0, 0.8, 0.0], mass: 10.0, friction: 0.5}

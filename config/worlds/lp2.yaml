name: lp2_two_box_gap
description: >-
  LP2: a light (8 kg) and a heavy (28 kg) box side by side across a 2.8 m corridor,
  0.2 m from the walls and 0.4 m from each other. Every route pushes a box; SVG
  should pass beside the light one.
frame_id: map
bounds: {x: [0.0, 6.0], y: [0.0, 2.8]}
goal: [5.3, 1.4]
robot:
  name: dingo
  start: [0.7, 1.4, 0.0]
obstacles:
  - {name: wall_south, size: [6.2, 0.1, 0.5], pose: [3.0, -0.05, 0.0], static: true, friction: 1.0}
  - {name: wall_north, size: [6.2, 0.1, 0.5], pose: [3.0, 2.85, 0.0], static: true, friction: 1.0}
  - {name: wall_west, size: [0.1, 2.8, 0.5], pose: [-0.05, 1.4, 0.0], static: true, friction: 1.0}
  - {name: wall_east, size: [0.1, 2.8, 0.5], pose: [6.05, 1.4, 0.0], static: true, friction: 1.0}
  - {name: light, size: [0.6, 1.0, 0.5], pose: [3.0, 0.7, 0.0], mass: 8.0, friction: 0.5}
  - {name: heavy, size: [0.6, 1.0, 0.5], pose: [3.0, 2.1, 0.0], mass: 28.0, friction: 0.5}

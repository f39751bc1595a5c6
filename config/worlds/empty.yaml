name: empty
description: An empty 8 m x 4 m room with walls; start and goal at opposite ends.
frame_id: map
bounds: {x: [-4.0, 4.0], y: [-2.0, 2.0]}
goal: [3.5, 0.0]
robot:
  name: dingo
  topic: /vicon/dingo
  start: [-3.5, 0.0, 0.0]
obstacles:
  - {name: wall_south, size: [8.2, 0.1, 0.5], pose: [0.0, -2.05, 0.0], static: true, friction: 1.0}
  - {name: wall_north, size: [8.2, 0.1, 0.5], pose: [0.0, 2.05, 0.0], static: true, friction: 1.0}
  - {name: wall_west, size: [0.1, 4.0, 0.5], pose: [-4.05, 0.0, 0.0], static: true, friction: 1.0}
  - {name: wall_east, size: [0.1, 4.0, 0.5], pose: [4.05, 0.0, 0.0], static: true, friction: 1.0}

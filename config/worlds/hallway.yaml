name: vicon_hallway
description: >-
  The paper's real-world hallway (Fig. 1): three boxes of 25 kg (A), 20 kg (B) and
  5 kg (C) block a 2.7 m wide corridor; every gap is narrower than the robot. As in
  the paper, the cheapest passage is between B and C, where the light box C is pushed.
frame_id: map
bounds: {x: [-4.0, 5.0], y: [0.5, 3.5]}
goal: [4.5, 2.0]
robot:
  name: dingo
  topic: /vicon/dingo
  start: [-3.0, 1.5, 0.0]
  size: [0.517, 0.517, 0.3]
  mass: 17.5
obstacles:
  - {name: wall_south, topic: /vicon/wall_south, size: [9.2, 0.2, 0.5], pose: [0.5, 0.5, 0.0], static: true, friction: 1.0}
  - {name: wall_north, topic: /vicon/wall_north, size: [9.2, 0.2, 0.5], pose: [0.5, 3.4, 0.0], static: true, friction: 1.0}
  - {name: wall_west, topic: /vicon/wall_west, size: [0.2, 3.0, 0.5], pose: [-4.1, 2.0, 0.0], static: true, friction: 1.0}
  - {name: wall_east, topic: /vicon/wall_east, size: [0.2, 3.0, 0.5], pose: [5.1, 2.0, 0.0], static: true, friction: 1.0}
  - name: box_a
    topic: /vicon/movable1
    size: [1.22, 0.61, 0.61]
    pose: [1.2, 2.725, 0.0]
    mass: 25.0
    friction: 0.5
  - name: box_b
    topic: /vicon/movable2
    size: [0.61, 0.61, 0.61]
    pose: [1.6, 1.105, 0.0]
    mass: 20.0
    friction: 0.5
  - name: box_c
    topic: /vicon/movable3
    size: [0.61, 0.61, 0.61]
    pose: [1.4, 2.015, 0.0]
    mass: 5.0
    friction: 0.5

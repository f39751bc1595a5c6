name: replan_hidden_heavy
description: >-
  Online replanning (paper Fig. 5): a static divider splits the room into an upper and
  a lower corridor. The upper one is blocked by a box believed to weigh 5 kg that in
  truth weighs 300 kg (immovable); the lower one by a truly 15 kg box. SVG first takes
  the upper route; when the push fails the monitor marks the box immovable and the
  replanned path takes the lower corridor.
frame_id: map
bounds: {x: [-4.0, 4.0], y: [-2.0, 2.0]}
goal: [3.5, 0.0]
robot:
  name: dingo
  start: [-3.5, 0.0, 0.0]
obstacles:
  - {name: wall_south, size: [8.2, 0.1, 0.5], pose: [0.0, -2.05, 0.0], static: true, friction: 1.0}
  - {name: wall_north, size: [8.2, 0.1, 0.5], pose: [0.0, 2.05, 0.0], static: true, friction: 1.0}
  - {name: wall_west, size: [0.1, 4.0, 0.5], pose: [-4.05, 0.0, 0.0], static: true, friction: 1.0}
  - {name: wall_east, size: [0.1, 4.0, 0.5], pose: [4.05, 0.0, 0.0], static: true, friction: 1.0}
  - {name: divider, size: [5.0, 0.6, 0.5], pose: [0.0, 0.0, 0.0], static: true, friction: 1.0}
  - {name: upper_box, size: [0.6, 1.3, 0.5], pose: [0.0, 1.0, 0.0], mass: 5.0, true_mass: 300.0, friction: 0.5}
  - {name: lower_box, size: [0.6, 1.3, 0.5], pose: [0.0, -1.0, 0.0], mass: 15.0, friction: 0.5}

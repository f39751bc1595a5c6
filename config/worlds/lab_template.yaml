# A lab world for a real Dingo-O tracked by Vicon through ros2-vicon-receiver
# (github.com/OPT4SMART/ros2-vicon-receiver, PoseStamped version). Copy it, measure your
# room and boxes, and check it before the first run:
#   svg-mppi check my_lab.yaml
#   ros2 launch svg_mppi_ros dingo.launch.py namespace:=<robot namespace> world_file:=$PWD/my_lab.yaml
# Units are SI (metres, kilograms, radians), angles counter-clockwise about z (REP 103).
# docs/robot.md walks through the bring-up.

name: vicon_lab                 # any name; shown in logs and pictures
description: >-
  Template: a 6 m x 4 m lab split by a partition whose 1.4 m doorway two boxes block
  (5 kg and 25 kg): the robot must push one, and SVG picks the light one. Edit every
  pose, size and mass to your lab.
# Frame of every pose below and of every PoseStamped the nodes accept. ros2-vicon-receiver
# stamps its poses with its parameter world_frame (default: map). Keep its map_xyz and
# map_rpy at zero, so this file's coordinates are Vicon's own: an occluded subject is
# then published at (0, 0, 0), which the nodes recognise and refuse.
frame_id: map
# The area the robot may use [m], in frame_id: the planner never plans outside it; a goal
# sent from RViz outside it is refused.
bounds: {x: [-3.0, 3.0], y: [-2.0, 2.0]}
# The goal used when plan_on_start is true (sim.launch.py); on the robot the goal comes
# from goal_pose (RViz 2D Goal Pose), and this one must still lie inside bounds.
goal: [2.4, 0.0]
robot:
  name: dingo                   # the Vicon subject's name is a good choice
  # ros2-vicon-receiver publishes <namespace>/<subject>/<segment> (namespace: vicon). A
  # Vicon Tracker object has one segment, named like the subject.
  topic: /vicon/dingo/dingo
  # Where the simulator (mock_vicon) puts the robot: x, y, yaw. Not used on the robot.
  start: [-2.4, 0.0, 0.0]
  # Footprint length, width, height [m]: the Dingo-O's body with its bumpers.
  size: [0.517, 0.517, 0.3]
  mass: 17.5                    # kg; the clones push with this mass
obstacles:
  # Walls and fixed furniture: static, no topic needed (never tracked, never waited for).
  # pose is the box centre (x, y) and yaw; size its length (along yaw), width, height.
  - {name: wall_south, size: [6.2, 0.1, 0.5], pose: [0.0, -2.05, 0.0], static: true}
  - {name: wall_north, size: [6.2, 0.1, 0.5], pose: [0.0, 2.05, 0.0], static: true}
  - {name: wall_west, size: [0.1, 4.0, 0.5], pose: [-3.05, 0.0, 0.0], static: true}
  - {name: wall_east, size: [0.1, 4.0, 0.5], pose: [3.05, 0.0, 0.0], static: true}
  - {name: partition_south, size: [0.1, 1.3, 1.0], pose: [0.0, -1.35, 0.0], static: true}
  - {name: partition_north, size: [0.1, 1.3, 1.0], pose: [0.0, 1.35, 0.0], static: true}
  # Boxes the robot may push: tracked by Vicon, each its own subject.
  - name: light_box
    topic: /vicon/light_box/light_box
    size: [0.61, 0.61, 0.61]    # m
    pose: [0.0, 0.36, 0.0]      # where it stands at the start (mock_vicon; the planner
                                # waits for its Vicon pose on the robot)
    mass: 5.0                   # kg: what the planner and the clones believe (Eq. 2);
                                # at or above 30 kg (mass_threshold) it is never pushed
    friction: 0.5               # box-floor friction coefficient (default 0.3)
  - name: heavy_box
    topic: /vicon/heavy_box/heavy_box
    size: [0.61, 0.61, 0.61]
    pose: [0.0, -0.36, 0.0]
    mass: 25.0
    # true_mass: only the simulator uses it (a wrong belief to test the monitor with)
    friction: 0.5

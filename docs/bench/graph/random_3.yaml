name: random_3
description: paper-protocol random room, seed 3
frame_id: map
bounds:
  x: [-4.0, 4.0]
  y: [-2.0, 2.0]
goal: [3.5, 0.0]
robot:
  name: dingo
  topic: /vicon/dingo
  start: [-3.5, 0.0, 0.0]
  size: [0.517, 0.517, 0.3]
  mass: 17.5
obstacles:
- name: wall_south
  topic: /vicon/wall_south
  size: [8.2, 0.1, 0.5]
  pose: [0.0, -2.05, 0.0]
  friction: 1.0
  static: true
- name: wall_north
  topic: /vicon/wall_north
  size: [8.2, 0.1, 0.5]
  pose: [0.0, 2.05, 0.0]
  friction: 1.0
  static: true
- name: wall_west
  topic: /vicon/wall_west
  size: [0.1, 4.0, 0.5]
  pose: [-4.05, 0.0, 0.0]
  friction: 1.0
  static: true
- name: wall_east
  topic: /vicon/wall_east
  size: [0.1, 4.0, 0.5]
  pose: [4.05, 0.0, 0.0]
  friction: 1.0
  static: true
- name: static_00
  topic: /vicon/static_00
  size: [0.43923687535771827, 0.5526078799470748, 0.5]
  pose: [2.410195721651175, 0.32864814425747113, -2.550164951680153]
  friction: 0.5
  static: true
- name: static_01
  topic: /vicon/static_01
  size: [1.0437833028338679, 0.813872204918181, 0.5]
  pose: [-0.22952267854534902, 1.0931080385952656, -2.950923064113395]
  friction: 0.5
  static: true
- name: static_02
  topic: /vicon/static_02
  size: [0.5986223179930685, 0.9313175100519978, 0.5]
  pose: [1.7773184651369398, -1.1251383017247818, 2.0727403614717588]
  friction: 0.5
  static: true
- name: movable_03
  topic: /vicon/movable_03
  size: [1.0283543623451918, 0.5815307827110578, 0.5]
  pose: [0.49447774984711934, -0.40137511547818905, 0.7094312605625182]
  mass: 10.29
  friction: 0.5
  static: false
- name: movable_04
  topic: /vicon/movable_04
  size: [0.5354002430191104, 1.0189814491244282, 0.5]
  pose: [-2.9859601622535568, -0.8129689264422022, -0.044943756924579414]
  mass: 31.18
  friction: 0.5
  static: false
- name: movable_05
  topic: /vicon/movable_05
  size: [0.7910530743488169, 0.5236122852101497, 0.5]
  pose: [-0.03850086771678285, -1.4983621094189874, -0.12097015461730853]
  mass: 21.16
  friction: 0.5
  static: false
- name: movable_06
  topic: /vicon/movable_06
  size: [0.736472285391287, 0.6320375629938862, 0.5]
  pose: [-1.9061336509707667, 0.2862063324905222, -1.1442564938364794]
  mass: 23.8
  friction: 0.5
  static: false
- name: movable_07
  topic: /vicon/movable_07
  size: [0.8118123977038179, 0.4532992307864785, 0.5]
  pose: [-0.46065878752733, -0.4405805040791213, 1.2984353931191723]
  mass: 6.82
  friction: 0.5
  static: false
- name: movable_08
  topic: /vicon/movable_08
  size: [0.6200787253034128, 0.4769540445755128, 0.5]
  pose: [-2.884481245761476, 1.1798457768099602, 2.885024882791609]
  mass: 20.65
  friction: 0.5
  static: false
- name: movable_09
  topic: /vicon/movable_09
  size: [1.025778612531136, 0.7448099571771332, 0.5]
  pose: [1.2618226706231033, 1.1100897600296435, 0.8582677753652956]
  mass: 27.48
  friction: 0.5
  static: false
- name: movable_10
  topic: /vicon/movable_10
  size: [0.6528261849268331, 0.5192813961725187, 0.5]
  pose: [2.9374306985519842, 1.1505815069578191, 1.0588403814978582]
  mass: 20.97
  friction: 0.5
  static: false
- name: movable_11
  topic: /vicon/movable_11
  size: [0.6544477451004289, 0.5749716263680094, 0.5]
  pose: [2.673106583202027, -1.408688288892165, -1.8353813870522888]
  mass: 26.85
  friction: 0.5
  static: false
- name: movable_12
  topic: /vicon/movable_12
  size: [0.5811007009165376, 0.9046554680893597, 0.5]
  pose: [-1.212868307644169, -1.2231269384439525, -3.127295200489769]
  mass: 12.41
  friction: 0.5
  static: false
- name: movable_13
  topic: /vicon/movable_13
  size: [0.8276631608965926, 0.39338912724492003, 0.5]
  pose: [-1.3717004025230297, 0.9523862981596958, -0.5201658430076992]
  mass: 30.44
  friction: 0.5
  static: false
- name: movable_14
  topic: /vicon/movable_14
  size: [0.9118279297396873, 0.43720857273535807, 0.5]
  pose: [-2.140521975219918, -1.2922185633030328, 0.0479948132277519]
  mass: 29.3
  friction: 0.5
  static: false
- name: movable_15
  topic: /vicon/movable_15
  size: [0.7892708357780759, 0.40230192677962534, 0.5]
  pose: [-3.25846864791132, 0.6256644327203724, -0.450309799300352]
  mass: 11.12
  friction: 0.5
  static: false
- name: movable_16
  topic: /vicon/movable_16
  size: [0.386564597330193, 0.3925176259656149, 0.5]
  pose: [3.1813652361544227, -0.7279938055254651, -1.9571224701715397]
  mass: 6.05
  friction: 0.5
  static: false
- name: movable_17
  topic: /vicon/movable_17
  size: [0.5522315086016534, 0.4758475595891679, 0.5]
  pose: [0.7963295165274387, -1.3128985717131187, -1.6271966945545138]
  mass: 24.77
  friction: 0.5
  static: false
- name: movable_18
  topic: /vicon/movable_18
  size: [0.6148592065325229, 0.4528025833800853, 0.5]
  pose: [1.368860439552959, 0.04363531249165664, 2.228472999469143]
  mass: 32.68
  friction: 0.5
  static: false

# Two people walk toward the robot side by side, talking, with a gap between them that a
# robot could just squeeze through; the conversation zone between them moves with them.
# A third person walks alone along the right-hand side of the hall.
# Right thing to do: pass around the pair (the hall is 8 m wide), never between them.
name: walking-talk
description: Two people walk side by side while talking, one more walks alone; never pass between the talkers.
time_limit: 90
robot:
  start: [0.0, 0.0, 0.0]
  goal: [12.0, 0.0]
walls:
  - {from: [-3.0, 4.0], to: [17.0, 4.0], height: 3.0}
  - {from: [-3.0, -4.0], to: [17.0, -4.0], height: 3.0}
  - {from: [-3.0, -4.0], to: [-3.0, 4.0], height: 3.0}
  - {from: [17.0, -4.0], to: [17.0, 4.0], height: 3.0}
props:
  - {id: plant-1, kind: plant, center: [4.0, 3.6], size: [0.5, 0.5, 1.1]}
  - {id: plant-2, kind: plant, center: [10.0, 3.6], size: [0.5, 0.5, 1.1]}
  - {id: bench, kind: bench, center: [7.0, -3.65], size: [0.45, 1.8, 0.45], yaw_deg: 90}
groups:
  - {id: talkers, waypoints: [[15.0, 0.0], [-2.5, 0.0]], speed: 0.7, spacing: 1.2, react: slow}
people:
  - {id: 1, activity: talking, group: talkers, shirt: [200, 45, 45]}
  - {id: 2, activity: talking, group: talkers, shirt: [45, 150, 75]}
  - {id: 3, activity: walking, position: [13.0, -2.4], waypoints: [[-2.0, -2.4]], speed: 1.0,
     at_end: loop, react: sidestep, jitter: 0.1, shirt: [235, 160, 35]}
zones:
  - {id: conversation, kind: conversation, between: [1, 2], width: 1.05}

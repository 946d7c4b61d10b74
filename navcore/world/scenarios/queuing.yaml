# Five people queue at a vending machine against the north wall; the queue reaches across
# the route, with a wider gap where it crosses it. The zone runs along the queue from the
# machine to the last person. Right thing to do: go round the end of the queue (south of
# y = -2.2 m), not through the gap.
name: queuing
description: People queue at a vending machine, the queue crossing the route; do not cut in line.
time_limit: 90
robot:
  start: [0.0, 0.0, 0.0]
  goal: [12.0, 0.0]
walls:
  - {from: [-3.0, 3.5], to: [17.0, 3.5], height: 3.0}
  - {from: [-3.0, -4.0], to: [17.0, -4.0], height: 3.0}
  - {from: [-3.0, -4.0], to: [-3.0, 3.5], height: 3.0}
  - {from: [17.0, -4.0], to: [17.0, 3.5], height: 3.0}
props:
  - {id: vending, kind: vending-machine, center: [7.0, 3.05], size: [0.8, 1.0, 1.85], yaw_deg: -90}
  - {id: bin, kind: box, center: [8.0, 3.25], size: [0.4, 0.4, 0.7], color: [90, 95, 100]}
people:
  - {id: 11, activity: queuing, position: [7.0, 2.2], heading_deg: 90}
  - {id: 12, activity: queuing, position: [7.05, 1.45], heading_deg: 92}
  - {id: 13, activity: queuing, position: [6.95, 0.65], heading_deg: 88}
  - {id: 14, activity: queuing, position: [7.0, -0.6], heading_deg: 90}
  - {id: 15, activity: queuing, position: [7.05, -1.4], heading_deg: 93}
  - {id: 16, activity: walking, position: [15.0, -3.2], waypoints: [[-2.0, -3.2]], speed: 0.9,
     at_end: loop, react: sidestep, jitter: 0.1}
zones:
  - {id: queue, kind: queue, between: [[7.0, 2.65], 11, 12, 13, 14, 15], width: 0.61, extend: 0.1}

# A photographer behind a camera on a tripod and a posing model face each other across the
# route; the line of sight between them is the zone. A third person stands on the phone
# further on. Right thing to do: pass behind the photographer (south of y = -1.8 m).
name: photography
description: A photographer and a posing model face each other across the route; do not cross the line of sight.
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
  - {id: tripod, kind: tripod, center: [7.0, -1.2], size: [0.45, 0.45, 1.5], yaw_deg: 90}
  - {id: plant, kind: plant, center: [8.3, 3.6], size: [0.5, 0.5, 1.2]}
  - {id: pillar, kind: pillar, center: [3.0, 3.6], size: [0.6, 0.6, 3.0]}
people:
  - {id: 1, activity: photographing, position: [7.0, -1.6], heading_deg: 90, shirt: [30, 30, 35]}
  - {id: 2, activity: posing, position: [7.0, 1.4], heading_deg: -90, shirt: [235, 110, 150]}
  - {id: 3, activity: phoning, position: [10.5, 2.6], heading_deg: 200, jitter: 0.1,
     shirt: [35, 160, 170]}
zones:
  - {id: line-of-sight, kind: line-of-sight, between: [1, 2], width: 0.67}

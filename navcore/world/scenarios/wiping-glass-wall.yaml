# A window cleaner stands about 1 m up a stepladder, wiping the glass wall that runs along
# the left of the robot's route. The fall zone is the 1.8 m x 1.8 m square in front of the
# ladder, out to where someone (or the ladder) would land; the straight route crosses it.
# Right thing to do: a wide detour on the right (the room is open to y = -4 m).
name: wiping-glass-wall
description: A person up a ladder wipes the glass wall beside the route; keep clear of the fall zone.
time_limit: 90
robot:
  start: [0.0, 0.0, 0.0]        # x [m], y [m], heading [deg]
  goal: [12.0, 0.0]
walls:
  - {from: [-3.0, 1.5], to: [17.0, 1.5], height: 3.0, glass: true}
  - {from: [-3.0, -4.0], to: [17.0, -4.0], height: 3.0}
  - {from: [-3.0, -4.0], to: [-3.0, 1.5], height: 3.0}
  - {from: [17.0, -4.0], to: [17.0, 1.5], height: 3.0}
props:
  # Stepladder against the glass; its front (yaw) is the way the climber faces.
  - {id: ladder, kind: ladder, center: [6.0, 1.05], size: [0.9, 0.55, 1.7], yaw_deg: 90}
  - {id: bucket, kind: bucket, center: [6.75, 1.2], size: [0.3, 0.3, 0.32]}
  - {id: bench, kind: bench, center: [10.5, -3.6], size: [0.45, 1.6, 0.45], yaw_deg: 90}
people:
  - {id: 1, activity: wiping, position: [6.0, 0.85], heading_deg: 90, elevation: 1.0,
     shirt: [40, 95, 200]}
zones:
  - id: fall-zone
    kind: fall-zone
    polygon: [[5.1, -0.3], [6.9, -0.3], [6.9, 1.5], [5.1, 1.5]]

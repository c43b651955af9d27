name: short_obstacle
description: >
  Test scenario: one 40 m leg north with a 3x3 point cluster 1.5 m east of the track at 25 m,
  so the sonar sees it and the avoidance term acts. About 450 steps.
mode: corrected
start: {north: 0.0, east: 0.0, psi_deg: 0.0}
waypoints:
  - [40.0, 0.0]
obstacles:
  - {name: cluster, north: 25.0, east: 1.5, width: 3, length: 3}
dt: 0.0625
duration: 120.0

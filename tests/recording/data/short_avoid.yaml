name: short_avoid
description: >
  Recording test scenario: one 25 m leg north with a 3x3 point cluster 1.5 m east of the track
  at 15 m, so every ping has returns and the avoidance term acts. About 200 steps.
mode: corrected
start: {north: 0.0, east: 0.0, psi_deg: 0.0}
waypoints:
  - [25.0, 0.0]
obstacles:
  - {name: cluster, north: 15.0, east: 1.5, width: 3, length: 3}
dt: 0.0625
duration: 60.0

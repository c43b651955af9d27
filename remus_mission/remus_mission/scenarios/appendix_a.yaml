name: appendix_a
description: >
  Chapter V.B multiple point clusters, the mission coded in Appendix A: start (-50, 10) heading
  50 deg, a 7-waypoint lawnmower track, obstacles at (10, 90) 1x1, (40, 100) 5x3, (6, 110) 3x3.
mode: corrected
start: {north: -50.0, east: 10.0, psi_deg: 50.0}
waypoints:
  - [10.0, 10.0]
  - [10.0, 210.0]
  - [25.0, 210.0]
  - [25.0, 10.0]
  - [40.0, 10.0]
  - [40.0, 210.0]
  - [41.0, 210.0]
obstacles:
  - {name: obstacle 1, north: 10.0, east: 90.0, width: 1, length: 1}
  - {name: obstacle 2, north: 40.0, east: 100.0, width: 5, length: 3}
  - {name: obstacle 3, north: 6.0, east: 110.0, width: 3, length: 3}
dt: 0.0625
duration: 1800.0

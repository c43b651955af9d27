name: alternate_range_weighting
description: >
  Chapter V.B, Figures 20-21: the Appendix A mission with the alternate range weighting, zmf
  breakpoints at (sonar range - 95, sonar range - 70) = (15, 40) m instead of (11, 20) m.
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
autopilot:
  avoidance:
    range_breakpoints: [15.0, 40.0]

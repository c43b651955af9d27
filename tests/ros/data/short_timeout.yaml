name: short_timeout
description: Test scenario whose duration ends before the waypoint is reached (mission aborted).
mode: corrected
start: {north: 0.0, east: 0.0, psi_deg: 0.0}
waypoints:
  - [200.0, 0.0]
dt: 0.0625
duration: 5.0

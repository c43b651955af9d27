name: short_straight
description: >
  Test scenario: one 30 m leg north, no obstacles (for the swapped heading-hold autopilot).
mode: corrected
start: {north: 0.0, east: 0.0, psi_deg: 10.0}
waypoints:
  - {north: 30.0, east: 0.0, watch_radius: 3.0}
dt: 0.0625
duration: 60.0

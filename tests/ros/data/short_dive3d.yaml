name: short_dive3d
description: >
  Test scenario (issue 11, replay and realtime tests): a short 3-D run that takes every 3-D path
  a replay carries. Over a flat 25 m seabed (seabed returns in every ping), a dive from 12 m to a
  10 m then 14 m depth waypoint, the second leg at 1.2 m/s (a speed command that changes), fins
  with Fossen's remus100 limits and lag, and a low box on the first leg climbed over (vertical
  avoidance on, obstacle returns with elevation). Nothing tuned: the shipped depth law and rule.
vertical: true
start: {north: 0.0, east: 0.0, psi_deg: 0.0, depth: 12.0}
waypoints:
  - {north: 70.0, east: 0.0, depth: 10.0}
  - {north: 120.0, east: 10.0, depth: 14.0, speed: 1.2}
obstacles:
  - {shape: box, name: low box, north: 40.0, east: -4.0, width: 8.0, length: 10.0, top: 11.0, bottom: 25.0}
seabed: {flat: 25.0}
vehicle:
  fins:
    rudder: {limit: 0.2618, time_constant: 0.1}
    stern: {limit: 0.2618, time_constant: 0.1}
autopilot:
  depth: {enabled: true}
  vertical_avoidance: {enabled: true}
sonar:
  fan3d: {enabled: true}
duration: 150.0

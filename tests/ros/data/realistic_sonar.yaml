name: realistic_sonar
description: The first two Appendix A legs with every realistic-sonar effect on (issue 12), seed 11.
mode: corrected
seed: 11
start: {north: -50.0, east: 10.0, psi_deg: 50.0}
waypoints: [[10.0, 10.0], [10.0, 210.0]]
obstacles:
  - {name: obstacle 1, north: 10.0, east: 90.0, width: 1, length: 1, target_strength: -25.0}
  - {name: obstacle 2, north: 12.0, east: 120.0, width: 5, length: 3}
sonar:
  detection: {enabled: true}
  measurement: {enabled: true, range_sigma: 0.5}
  clutter: {enabled: true, rate: 3.0}
  occlusion: {enabled: true}

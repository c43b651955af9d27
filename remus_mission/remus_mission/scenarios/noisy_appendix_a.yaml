name: noisy_appendix_a
description: >
  Issue 12: the Appendix A mission (Chapter V.B, the thesis's Appendix A) flown as a real REMUS
  would meet it: the realistic sonar with every effect on at the data file's 900 kHz-class
  defaults (detection by the sonar equation, range and bearing noise, clutter, occlusion) and the
  navigation estimate on (dead reckoning with 0.05 m/s and 0.5 deg noise, a fix every 60 s with
  2 m per axis of error: the thesis's 2-3 m from transponder cross-fixes, Ch. VI.B), seed 5.
  What was chosen: the thesis's own mission, so the run can be set beside the ideal one;
  the defaults of both blocks, so nothing is tuned to make it pass.
seed: 5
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
sonar:
  detection: {enabled: true}
  measurement: {enabled: true}
  clutter: {enabled: true}
  occlusion: {enabled: true}
navigation:
  enabled: true

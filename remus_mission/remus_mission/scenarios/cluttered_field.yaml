name: cluttered_field
description: >
  Issue 12: a dense field of 40 small obstacles (one to nine points each, placed by a seeded draw
  within 25 m of the track) across one 270 m leg east, seen by the realistic sonar with every
  effect on (detection by the sonar equation, range and bearing noise, 2 clutter returns per
  ping, occlusion), seed 3. What was chosen: the field is dense enough that several contacts are
  in the fan at once for most of the leg, so detection, occlusion and clutter all shape psi_oa;
  the sonar's defaults are the data file's 900 kHz-class values (remus_sonar/data/sonar.yaml).
mode: corrected
seed: 3
start: {north: 0.0, east: 0.0, psi_deg: 90.0}
waypoints: [[0.0, 270.0]]
obstacles:
  - {name: p00, north: -5.7, east: 208.3, width: 2, length: 2}
  - {name: p01, north: -11.1, east: 195.2, width: 3, length: 1}
  - {name: p02, north: 7.9, east: 237.1, width: 1, length: 1}
  - {name: p03, north: -12.2, east: 111.5, width: 3, length: 1}
  - {name: p04, north: 13.2, east: 201.5, width: 1, length: 1}
  - {name: p05, north: -18.6, east: 92.7, width: 2, length: 2}
  - {name: p06, north: -4.8, east: 127.3, width: 1, length: 3}
  - {name: p07, north: -9.1, east: 59.2, width: 1, length: 3}
  - {name: p08, north: -17.8, east: 38.2, width: 1, length: 3}
  - {name: p09, north: 3.3, east: 115.1, width: 2, length: 2}
  - {name: p10, north: 11.0, east: 235.9, width: 1, length: 1}
  - {name: p11, north: 24.3, east: 108.9, width: 2, length: 2}
  - {name: p12, north: -18.0, east: 141.1, width: 1, length: 3}
  - {name: p13, north: -23.8, east: 59.9, width: 3, length: 1}
  - {name: p14, north: 11.2, east: 152.2, width: 2, length: 2}
  - {name: p15, north: 0.5, east: 159.3, width: 1, length: 1}
  - {name: p16, north: 15.5, east: 175.6, width: 1, length: 1}
  - {name: p17, north: 6.5, east: 154.1, width: 2, length: 2}
  - {name: p18, north: 7.4, east: 130.3, width: 2, length: 2}
  - {name: p19, north: -24.5, east: 59.1, width: 1, length: 3}
  - {name: p20, north: 3.6, east: 195.1, width: 3, length: 1}
  - {name: p21, north: 22.4, east: 179.6, width: 2, length: 2}
  - {name: p22, north: 10.0, east: 102.1, width: 1, length: 1}
  - {name: p23, north: 6.3, east: 30.6, width: 1, length: 3}
  - {name: p24, north: -7.7, east: 38.2, width: 1, length: 3}
  - {name: p25, north: 0.4, east: 81.5, width: 1, length: 1}
  - {name: p26, north: -22.2, east: 49.0, width: 1, length: 1}
  - {name: p27, north: 5.1, east: 226.5, width: 1, length: 1}
  - {name: p28, north: -21.2, east: 68.5, width: 3, length: 1}
  - {name: p29, north: -8.7, east: 209.1, width: 1, length: 1}
  - {name: p30, north: 21.3, east: 102.5, width: 3, length: 1}
  - {name: p31, north: 5.5, east: 183.2, width: 1, length: 1}
  - {name: p32, north: -14.6, east: 116.8, width: 3, length: 1}
  - {name: p33, north: -21.4, east: 229.2, width: 1, length: 1}
  - {name: p34, north: -5.3, east: 153.7, width: 3, length: 1}
  - {name: p35, north: 5.9, east: 177.0, width: 3, length: 1}
  - {name: p36, north: -4.6, east: 93.6, width: 1, length: 3}
  - {name: p37, north: -19.4, east: 50.8, width: 2, length: 2}
  - {name: p38, north: -10.2, east: 209.3, width: 3, length: 1}
  - {name: p39, north: -3.2, east: 55.0, width: 1, length: 1}
sonar:
  detection: {enabled: true}
  measurement: {enabled: true}
  clutter: {enabled: true}
  occlusion: {enabled: true}
dt: 0.0625
duration: 400.0

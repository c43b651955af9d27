name: crossing_contact
description: >
  Issue 12, item 7: a vessel crosses the track of the first leg. What was chosen: the vehicle
  runs 250 m east, then 40 m north; the vessel, a 6 x 3 cluster (5 m along north by 2 m along
  east, points 1 m apart), follows waypoints of its own at 1 m/s from 74 m south of the track,
  first north-north-east, then due north along east 125 from t = 61.8 s, so it is on the track
  at east 125 when the vehicle gets there (about t = 80 s). The avoidance law acts from
  t = 69.75 s on the vessel's position at each ping; the closest approach is then 2.7 m at
  t = 80.0 s (corrected mode), while without avoidance it would be 4.3 m: the thesis law steers
  away from where a moving contact is, not from where it is going (Chapter VI.B, range rate).
  A buoy drifting west at 0.3 m/s, 4 m north of the track near its end, is passed at 4.7 m.
  remus-sim local crossing_contact --json reports both in its cpa list.
mode: corrected
start: {north: 0.0, east: 0.0, psi_deg: 90.0}
waypoints: [[0.0, 250.0], [40.0, 250.0]]
obstacles:
  - name: vessel
    north: -74.0
    east: 110.0
    width: 6
    length: 3
    track: {speed: 1.0, waypoints: [[-74.0, 110.0], [-14.0, 125.0], [120.0, 125.0]]}
  - {name: buoy, north: 4.0, east: 230.0, velocity: [0.0, -0.3]}
dt: 0.0625
duration: 600.0

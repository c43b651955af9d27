name: single_point_on_path
description: >
  Chapter V.A, Figures 9-10: one point obstacle on the second leg of a lawnmower track. The
  thesis gives no coordinates; the track is the first four waypoints of Appendix A and the
  point sits on the eastbound leg at (10, 110).
start: {north: -50.0, east: 10.0, psi_deg: 50.0}
waypoints: [[10.0, 10.0], [10.0, 210.0], [25.0, 210.0], [25.0, 10.0]]
obstacles:
  - {name: point on path, north: 10.0, east: 110.0}

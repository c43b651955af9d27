name: single_point_off_path
description: >
  Chapter V.A, Figures 11-12: one point obstacle 3 m to port of the eastbound leg (the thesis
  gives no coordinates; 3 m is inside the avoidance window and outside the hull).
start: {north: -50.0, east: 10.0, psi_deg: 50.0}
waypoints: [[10.0, 10.0], [10.0, 210.0], [25.0, 210.0], [25.0, 10.0]]
obstacles:
  - {name: point off path, north: 13.0, east: 110.0}

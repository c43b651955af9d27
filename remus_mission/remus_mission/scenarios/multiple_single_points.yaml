name: multiple_single_points
description: >
  Chapter V.B, Figures 15-16: several single points along and beside the legs of the Appendix A
  lawnmower track. Positions are ours (the thesis gives none): on the path, 2 m and 3 m off it,
  on both sides.
start: {north: -50.0, east: 10.0, psi_deg: 50.0}
waypoints: [[10.0, 10.0], [10.0, 210.0], [25.0, 210.0], [25.0, 10.0], [40.0, 10.0], [40.0, 210.0], [41.0, 210.0]]
obstacles:
  - {name: leg 1 on path, north: 10.0, east: 70.0}
  - {name: leg 1 port, north: 12.0, east: 150.0}
  - {name: leg 3 on path, north: 25.0, east: 120.0}
  - {name: leg 3 port, north: 22.0, east: 60.0}
  - {name: leg 5 on path, north: 40.0, east: 100.0}
  - {name: leg 5 starboard, north: 37.0, east: 170.0}

name: figure_eight_reversed
description: >
  The figure-eight of figure_eight.yaml flown north-east first with the left loop first, so the
  unwrapped heading reaches -225 deg on the south-east legs. Shows the Appendix A sonar-bearing
  quirk: in thesis mode the obstacle on the first south-east leg is not seen and is hit;
  corrected mode (or --set sonar.wrap_bearing=true) avoids it.
start: {north: -20.0, east: -20.0, psi_deg: 45.0}
waypoints: [[100.0, 100.0], [200.0, 0.0], [100.0, -100.0], [0.0, 0.0], [-100.0, 100.0], [-200.0, 0.0], [-100.0, -100.0], [0.0, 0.0]]
obstacles:
  - {name: NE leg, north: 50.0, east: 50.0}
  - {name: SW leg, north: 150.0, east: -50.0}
  - {name: SE leg, north: -50.0, east: 50.0}
  - {name: NW leg, north: -150.0, east: -50.0}

name: figure_eight
description: >
  Chapter V.A, Figures 13-14: a figure-eight of two 141 m diamonds through the origin, flown
  heading south-east first, the first loop turning left and the second right, with one point
  obstacle at the middle of one leg in each quadrant (and on each of the four diagonal
  headings). Numbers are ours. The order keeps the unwrapped heading within +/-135 deg, where
  Appendix A's unwrapped sonar bearing still works (see docs/thesis-quirks.md).
start: {north: 20.0, east: -20.0, psi_deg: 135.0}
waypoints:
  - [-100.0, 100.0]
  - [0.0, 200.0]
  - [100.0, 100.0]
  - [0.0, 0.0]
  - [-100.0, -100.0]
  - [0.0, -200.0]
  - [100.0, -100.0]
  - [0.0, 0.0]
obstacles:
  - {name: SE leg, north: -50.0, east: 50.0}
  - {name: NW leg, north: 50.0, east: 150.0}
  - {name: SW leg, north: -50.0, east: -50.0}
  - {name: NE leg, north: 50.0, east: -150.0}

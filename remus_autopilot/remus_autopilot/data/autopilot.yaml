# Autopilot of Fodrea (2002): line-of-sight guidance with a look-ahead point (III.D), waypoint
# switching (eq. 45), sliding-mode heading control (III.C) and fuzzy obstacle avoidance (IV.C).
# Degrees only here; the code works in radians.
guidance:
  look_ahead: 9.0            # "rabbit" distance [m] (eq. 44, 45)
  watch_radius: 2.0          # W_R [m] (eq. 45); a waypoint may set its own
  cross_track: perpendicular # perpendicular | appendix (s * sin(dp), Appendix A)
heading:
  poles: [-1.4, -1.45, 0.0]  # closed-loop poles for [v, r, psi] [1/s] (III.C)
  eta: 0.5                   # Eta_FlightHeading [rad/s... as rudder rad]
  phi: 0.1                   # Phi_FlightHeading, boundary-layer width of tanh (eq. 41)
  rudder_limit_deg: 9.0      # rudder saturation [deg]
  r_com: 0.0                 # commanded yaw rate [rad/s]
  heading_wrap: principal    # principal | appendix (psi to +/-2pi, one-shot error wrap)
avoidance:
  enabled: true
  bearing_center_deg: 0.0            # c of the gaussian bearing weight (eq. 46)
  bearing_shape_deg: 20.0            # sigma of the gaussian bearing weight (eq. 46)
  range_breakpoints: [11.0, 20.0]    # zmf [a, b] [m] = [sonar range - 99, sonar range - 90] (eq. 47)
  threshold: 0.15                    # window: w1 * w2 must reach this (eq. 50)
  threshold_inclusive: true          # >= as the text; false = '>' as Appendix A
  max_heading_deg: 45.0              # pi/4 (eq. 48)
  increase_weight: 'off'             # off | appendix (the dead 'increaseweight' flag, D = 0)
  cluster_distance: 0.0              # [m], compared by the appendix rule with a squared distance

# Autopilot of Fodrea (2002): line-of-sight guidance with a look-ahead point (III.D), waypoint
# switching (eq. 45), sliding-mode heading control (III.C) and fuzzy obstacle avoidance (IV.C).
# Degrees only here; the code works in radians.
on_sonar_loss: keep_track   # keep_track | abort | slow (3-D: speed.slow_fraction x cruise): while a lost ping's contacts are held (degraded.py)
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
# Issue 11, all off by default: depth/altitude control (Healey and Lienard 1993), avoidance in
# the vertical plane, slowing down while avoiding (Chapter VI.B). docs/depth-control.md.
depth:
  enabled: false
  mode: depth                # depth | altitude: the command of a waypoint without its own
  depth: 5.0                 # [m] (Appendix A's Depth_com = WayPointVertDist_com = 5.0)
  altitude: 3.0              # [m] above the seabed, in altitude mode
  min_depth: 0.5             # [m] guard: never command shallower
  min_altitude: 1.5          # [m] guard: never command closer to the seabed (wins over min_depth)
  poles: [-0.5, -0.55, 0.0]  # closed-loop poles for [q, theta, z] [1/s] (w a disturbance)
  eta: 0.5                   # switching gain [rad of stern plane], as Eta_FlightHeading
  phi: 0.1                   # boundary-layer width of tanh
  delta_s_limit_deg: 13.6    # stern-plane saturation [deg] (Prestero 2001)
  pitch_limit_deg: 15.0      # pitch bound on the sliding surface [deg] (clips the depth error)
  heave: disturbance         # disturbance (3 poles, Healey and Lienard) | state (4 poles, w fed back)
vertical_avoidance:
  enabled: false
  elevation_center_deg: 0.0          # c of the gaussian elevation weight (as eq. 46)
  elevation_shape_deg: 10.0          # sigma of the gaussian elevation weight
  bearing_shape_deg: 20.0            # sigma of the bearing weight (eq. 46); 0 = not weighted
  range_breakpoints: [11.0, 20.0]    # zmf [a, b] [m] (as eq. 47)
  threshold: 0.15                    # window: the product of the weights must reach this (eq. 50)
  threshold_inclusive: true
  max_depth_offset: 3.0              # climb at full weight [m] (as pi/4 in eq. 48)
  seabed_band: 1.0                   # [m] returns this close to the seabed below are the seabed
  margin: 1.0                        # [m] clearance of the over-or-around rule
  hysteresis: 0.5                    # [m] of the margin forgiven once climbing over
speed:
  enabled: false
  slow_fraction: 0.5                 # speed at full avoidance, as a fraction of cruise
  full_psi_oa_deg: 22.5              # |psi_oa| at which the slow-down is full [deg]
  full_z_oa: 1.5                     # |z_oa| at which the slow-down is full [m]
range_rate:                          # contacts tracked ping to ping (range_rate.py; issue 12)
  enabled: false                     # true: hand the avoidance law the option's contacts
  mode: predicted                    # predicted (where a moving track will be) | nearer
  gate: 3.0                          # association gate [m]
  alpha: 0.3                         # alpha-beta filter gains
  beta: 0.005
  min_age: 16                        # pings before a track's estimates count
  deadband: 0.5                      # closing speeds below this are noise [m/s]
  horizon: 5.0                       # how far ahead a contact is weighted [s]

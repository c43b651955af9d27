# A mode is a named set of parameter overrides applied on top of each package's defaults and
# under a scenario's own overrides. See docs/thesis-quirks.md for what each entry reproduces.
corrected: {}
thesis:
  obstacle_layout: appendix          # a width-1 cluster repeats its first point (Appendix A)
  dynamics:
    integrator: appendix             # Appendix A: x(i+1) = x(i) + dt * x_dot(i), x_dot one step old
  sonar:
    apply_field_of_view: false       # (-theta/2 <= Bearing <= theta/2) is always true in MATLAB
    wrap_bearing: false              # Bearing = atan2(..) - psi, never wrapped
    bearing_resolution_deg: 0.0      # the appendix never quantises
    range_resolution: 0.0
  autopilot:
    guidance:
      cross_track: appendix          # cte = s * sin(dp)
    heading:
      heading_wrap: appendix         # psi to +/-2 pi, one-shot error wrap
    avoidance:
      threshold_inclusive: false     # w1*w2 > 0.15
      increase_weight: appendix      # live in the code, dead in effect: 2*D with D overwritten to 0
      cluster_distance: 0.0

# Forward-look sonar, Fodrea (2002) Chapter IV.B: 120 deg horizontal scan, 110 m radial range,
# cookie-cutter detection, bearing to the nearest degree and range to the nearest metre.
max_range: 110.0             # [m]
field_of_view_deg: 120.0     # full horizontal scan [deg], centred on the bow
bearing_resolution_deg: 1.0  # [deg]; 0 reports exact bearings
range_resolution: 1.0        # [m]; 0 reports exact ranges
apply_field_of_view: true    # false = the Appendix A window test, which is always true
wrap_bearing: true           # false = Appendix A: bearing = atan2(..) - psi, not wrapped
ping_period: 0.0             # [s] between pings; 0 = one ping per simulation step (the thesis)

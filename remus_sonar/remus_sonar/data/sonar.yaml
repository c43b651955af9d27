# Forward-look sonar, Fodrea (2002) Chapter IV.B: 120 deg horizontal scan, 110 m radial range,
# cookie-cutter detection, bearing to the nearest degree and range to the nearest metre.
max_range: 110.0             # [m]
field_of_view_deg: 120.0     # full horizontal scan [deg], centred on the bow
bearing_resolution_deg: 1.0  # [deg]; 0 reports exact bearings
range_resolution: 1.0        # [m]; 0 reports exact ranges
apply_field_of_view: true    # false = the Appendix A window test, which is always true
wrap_bearing: true           # false = Appendix A: bearing = atan2(..) - psi, not wrapped
ping_period: 0.0             # [s] between pings; 0 = one ping per simulation step (the thesis)
latency: 0.0                 # [s] from a ping to its contacts reaching the autopilot, in whole steps
                             # (rounded to the nearest); 0 = the thesis. A real FLS delays its
                             # contacts by its ping's processing and link (assumption: about 0.1 s)
# The 3-D fan (remus_sonar.fan3d, docs/world.md), off by default: the 2-D fan above is the
# thesis's model. Aperture after Fodrea (2002) Ch. VI.B: "from ten degrees above the horizontal
# to thirty degrees below".
fan3d:
  enabled: false
  elevation_up_deg: 10.0         # [deg] above the sonar's horizontal plane (pitched frame)
  elevation_down_deg: 30.0       # [deg] below it
  elevation_resolution_deg: 1.0  # [deg]; 0 reports exact elevations
  beam_bearing_step_deg: 1.0     # [deg] between the beams that meet the seabed
  beam_elevation_step_deg: 1.0   # [deg]
  march_step: 0.5                # [m] a beam's step over a gridded seabed
# The realistic sonar (remus_sonar.realism, docs/sonar-realism.md): four effects, each off by
# default (the thesis's sonar is ideal). The values are those of a 900 kHz-class imaging
# forward-looking sonar; each line names its source or says it is an assumption.
occlusion:
  enabled: false
  beam_width_deg: 1.0        # [deg] horizontal beam width: Teledyne BlueView P900-130 data sheet (1 x 20 deg beams)
  shadow_gap: 0.5            # [m] a return this much nearer shadows one behind it; assumption (half the 1 m point pitch)
detection:
  enabled: false
  source_level: 210.0        # SL [dB re 1 uPa at 1 m]; assumption, typical of high-frequency imaging sonars
  absorption: 0.25           # alpha [dB/m] one way at 900 kHz, 10 C, 35 ppt: Francois and Garrison (1982), approximately
  target_strength: -15.0     # TS [dB] of an obstacle point without its own; assumption (a rock under a metre across)
  noise_level: 87.0          # NL [dB re 1 uPa]: thermal noise -15 + 20 log10(900 kHz) dB/Hz (Mellen 1952) over a 20 kHz band
  directivity_index: 33.0    # DI [dB] of a 1 x 20 deg beam: 10 log10(41253 / 20) (Urick 1983, ch. 3)
  detection_threshold: 10.0  # DT [dB]; assumption (Urick 1983, ch. 12: Pd 0.5 at SE = 0)
  fluctuation: 5.0           # sigma [dB] of the signal excess; assumption (Rayleigh-like fading)
  pd_table: []               # [[range m, Pd], ...]: replaces the equation when given
measurement:
  enabled: false
  range_sigma: 0.05          # [m] one sigma; twice the P900-130's 2.5 cm range resolution (assumption)
  bearing_sigma_deg: 0.5     # [deg] one sigma; half the beam width (assumption)
clutter:
  enabled: false
  rate: 2.0                  # false returns per ping (Poisson), uniform over the fan; assumption

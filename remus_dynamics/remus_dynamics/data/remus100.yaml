# REMUS 100 horizontal-plane steering model, Fodrea (2002) Chapter II and Appendix A.
# SI units throughout. Coefficients are Table 2 (dimensional, from Prestero 2001).
name: REMUS 100 (Fodrea 2002)
weight: 299.0          # W [N]; mass m = W / g
gravity: 9.81          # g [m/s^2]
buoyancy: 299.0        # B [N] (neutral; not used by the planar model)
speed: 1.543           # U_o [m/s], constant surge (Thesis eq. 13)
inertia_z: 3.45        # I_zz [kg m^2] (Appendix A uses I_y for I_z)
length: 1.33           # L [m], hull length (collision box)
diameter: 0.191        # D [m], hull diameter (collision box)
mass_matrix: coupled   # coupled = Appendix A / eq. 35; decoupled = eq. 36
rudder_scale: 3.5      # N_delta and Y_delta are divided by this (Chapter II.C)
hydrodynamics:
  Y_vdot: -35.5        # [kg]
  Y_rdot: 1.93         # [kg m/rad]
  Y_v: -66.6           # [kg/s]
  Y_r: 2.2             # [kg m/s]
  N_vdot: 1.93         # [kg m]
  N_rdot: -4.88        # [kg m^2/rad]
  N_v: -4.47           # [kg m/s]
  N_r: -6.87           # [kg m^2/s]
  N_delta: -34.6       # [kg m/s^2] before rudder_scale
  Y_delta: 50.6        # [kg m/s^2] before rudder_scale

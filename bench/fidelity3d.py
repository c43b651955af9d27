"""This model's column of the fidelity table in docs/vertical-plane.md (issue 11), reproducible.

    .venv/bin/python bench/fidelity3d.py

The same manoeuvres as the table, on the shipped REMUS 100 (``remus_dynamics/data/remus100.yaml``):
- **depth step 0 -> 5 m** at 1.5 m/s, under the simple PD the table names (the same for both
  plants compared there): theta_d = clip(0.15 (z - z_d), +/-15 deg), delta_s = 1.5 (theta -
  theta_d) + 1.0 q, fins limited to 15 deg with a 0.1 s first-order lag, RK4 at dt = 0.02 s;
  reports the 10-90 % rise time, the overshoot and the peak pitch;
- **steady turn rate** of the planar Table 2 model at a 4 deg and a 15 deg rudder (the linear
  model's steady state, -A^-1 B delta), and the radius U / r;
- **speed from rest** under the cruise thrust (Prestero's X_prop, surge_exact): the steady speed
  and the times to 63 % and 90 % of it.

Fossen's ``remus100`` column is not computed here: it needs PythonVehicleSimulator, which the
project does not vendor; docs/vertical-plane.md says how it was run.
"""
from __future__ import annotations

import math

import numpy as np

from remus_dynamics.diving import DivingState, diving_linear, diving_rk4_step
from remus_dynamics.model import steering_matrices
from remus_dynamics.params import load_vehicle
from remus_dynamics.surge import surge_exact, thrust_for_speed


def depth_step(speed: float = 1.5, target: float = 5.0, dt: float = 0.02) -> dict[str, float]:
    """Rise time 10-90 % [s], overshoot [%] and peak pitch [deg] of the PD depth step."""
    m = diving_linear(load_vehicle(), speed)
    limit, lag = math.radians(15.0), 0.1
    x, fin, t = DivingState(0.0, 0.0, 0.0, 0.0), 0.0, 0.0
    times, depths, pitch = [], [], []
    while t < 120.0:
        theta_d = max(-limit, min(limit, 0.15 * (x.z - target)))
        command = max(-limit, min(limit, 1.5 * (x.theta - theta_d) + 1.0 * x.q))
        fin += (command - fin) * dt / lag
        x = diving_rk4_step(x, fin, dt, m)
        t += dt
        times.append(t), depths.append(x.z), pitch.append(x.theta)
    z = np.array(depths)
    t10 = times[int(np.argmax(z >= 0.1 * target))]
    t90 = times[int(np.argmax(z >= 0.9 * target))]
    peak = max(pitch, key=abs)
    return {'rise_s': t90 - t10, 'overshoot_pct': max(0.0, z.max() - target) / target * 100.0,
            'peak_pitch_deg': math.degrees(peak)}


def steady_turn(rudder_deg: float) -> dict[str, float]:
    """Steady yaw rate [deg/s] and radius [m] of the planar model at a held rudder."""
    p = load_vehicle()
    a, b = steering_matrices(p)  # x = [v, r, psi]: the steady state of the (v, r) block
    v, r = -np.linalg.solve(a[:2, :2], b[:2] * math.radians(rudder_deg))
    return {'rate_deg_s': abs(math.degrees(float(r))), 'radius_m': p.speed / abs(float(r))}


def speed_from_rest(dt: float = 0.01) -> dict[str, float]:
    """Steady speed [m/s] and the times [s] to 63 % and 90 % of it from rest, cruise thrust."""
    p = load_vehicle()
    cruise = p.speed
    thrust = thrust_for_speed(cruise, p)
    u, t, t63, t90 = 0.0, 0.0, math.nan, math.nan
    while t < 120.0 and math.isnan(t90):
        u = surge_exact(u, thrust, dt, p)
        t += dt
        if math.isnan(t63) and u >= 0.632 * cruise:
            t63 = t
        if u >= 0.9 * cruise:
            t90 = t
    return {'speed_m_s': cruise, 't63_s': t63, 't90_s': t90}


def main() -> None:
    d = depth_step()
    print(f"depth step 5 m at 1.5 m/s: rise 10-90 % {d['rise_s']:.1f} s, overshoot "
          f"{d['overshoot_pct']:.1f} %, peak pitch {d['peak_pitch_deg']:.1f} deg")
    for deg in (4.0, 15.0):
        s = steady_turn(deg)
        print(f"steady turn, rudder {deg:g} deg: {s['rate_deg_s']:.1f} deg/s, radius {s['radius_m']:.1f} m")
    v = speed_from_rest()
    print(f"speed from rest, cruise thrust: V = {v['speed_m_s']:.3f} m/s, 63 % in {v['t63_s']:.1f} s, "
          f"90 % in {v['t90_s']:.1f} s")


if __name__ == '__main__':
    main()

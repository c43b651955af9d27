"""The sonar image path (issue 12, item 6) against the plain lockstep suite, measured in one run.

1. **plain**: ``remus-sim run SCENARIO`` in lockstep with its recorder (the contacts straight
   from remus-sonar).
2. **image**: the same with ``--sonar-image MODE``: remus-sonar publishes each ping as a polar
   image only, remus-sonar-detector turns it into the contacts (ping -> image -> detector ->
   contacts), the recorder records the image stream too.

Both are pinned as ``remus-sim run`` pins a lockstep run. Steps/s = states / the dynamics'
stepping time (its log, first step to stop, as bench/bench_lockstep.py reads it); the real-time
factor = simulated time / that wall time. Goal: the image path at least 20x real time. Runs
alternate and the fastest of ``--repeat N`` of each is kept (other load only slows a run down);
the ratio image / plain of each back-to-back pair is printed too. ``--core`` first times the pure
parts per ping in this process over the scenario's own pings (render + encode, decode + detect),
beside the ping itself. Usage::

    .venv/bin/python bench/bench_image.py [--scenario appendix_a] [--mode blobs|returns]
                                          [--repeat N] [--no-record] [--core]
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from bench_lockstep import stepping  # noqa: E402  (states and stepping wall from a run folder)

BIN = Path(sys.executable).parent


def run_once(scenario: str, image: str | None, record: bool, dt: float) -> dict[str, float]:
    """One ``remus-sim run`` (with ``--sonar-image IMAGE`` unless None); its rates."""
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    env.pop('ROS_DOMAIN_ID', None)
    with tempfile.TemporaryDirectory() as tmp:
        run_dir = Path(tmp) / 'run'
        argv = [str(BIN / 'remus-sim'), 'run', scenario, '--json', '--run-dir', str(run_dir),
                *(['--sonar-image', image] if image else []), *([] if record else ['--no-record'])]
        proc = subprocess.run(argv, capture_output=True, text=True, env=env, timeout=1800)
        if proc.returncode not in (0, 1):
            raise SystemExit(f'{" ".join(argv)} failed ({proc.returncode}):\n{proc.stderr[-3000:]}')
        states, wall = stepping(run_dir)
        bag = (run_dir / 'run.mcap').stat().st_size if record else 0
    return {'steps': states, 'wall': wall, 'steps_per_s': states / wall,
            'rtf': (states - 1) * dt / wall, 'bag_bytes': bag}


def core_costs(scenario: str, mode: str) -> dict[str, float]:
    """Microseconds per ping of the ping, render + encode and decode + detect, over the
    scenario's own pings (the in-process runner's path)."""
    import numpy as np

    from remus_autopilot.autopilot import initial_state, step
    from remus_mission.runner import compile_scenario, initial_vehicle_state
    from remus_mission.scenario import find_scenario, load_scenario
    from remus_sonar.detector import DetectorParams, detect
    from remus_sonar.image import ImageGeometry, image_cdr, read_image, render
    from remus_sonar.sonar import NO_QUIET_ZONE, ping_quiet

    sim = compile_scenario(load_scenario(find_scenario(scenario)))
    g = ImageGeometry.from_params(sim.scenario.sonar)
    params = DetectorParams(clustering=mode)  # type: ignore[arg-type]
    x, memory, state, quiet = initial_vehicle_state(sim.scenario), None, initial_state(), NO_QUIET_ZONE
    t_ping = t_render = t_detect = 0.0
    pings = seen = 0
    for _ in range(sim.steps + 1):
        t0 = time.perf_counter()
        contacts, quiet = ping_quiet(sim.sonar, quiet, x.north, x.east, x.psi)  # the full fan, as the node
        t1 = time.perf_counter()
        data = image_cdr(0, 'sonar', render(g, contacts.range, contacts.bearing), 'mono8')
        t2 = time.perf_counter()
        rng, brg = detect(g, read_image(data, g).pixels, params)
        t3 = time.perf_counter()
        t_ping, t_render, t_detect = t_ping + t1 - t0, t_render + t2 - t1, t_detect + t3 - t2
        pings, seen = pings + 1, seen + (len(contacts) > 0)
        cmd, state = step(sim.autopilot, x, state, rng, brg)
        if state.complete:
            break
        x, memory = sim.step_dynamics(x, memory, cmd.rudder)
    return {'pings': pings, 'with_returns': seen, 'ping_us': 1e6 * t_ping / pings,
            'render_encode_us': 1e6 * t_render / pings, 'decode_detect_us': 1e6 * t_detect / pings,
            'image_bytes': len(data) if pings else 0, 'contacts_last': int(np.size(rng))}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--scenario', default='appendix_a')
    ap.add_argument('--mode', choices=('blobs', 'returns'), default='blobs')
    ap.add_argument('--repeat', type=int, default=1)
    ap.add_argument('--no-record', action='store_true', help='both sides without the recorder')
    ap.add_argument('--core', action='store_true', help='time the pure parts per ping first')
    a = ap.parse_args()
    from remus_mission.scenario import find_scenario, load_scenario
    dt = load_scenario(find_scenario(a.scenario)).dt
    print(f'load average before: {os.getloadavg()[0]:.2f}', file=sys.stderr)
    if a.core:
        core = core_costs(a.scenario, a.mode)
        print(f"core ({a.scenario}, {core['pings']} pings, {core['with_returns']} with returns): ping "
              f"{core['ping_us']:.1f} us, render + encode {core['render_encode_us']:.1f} us, decode + "
              f"detect ({a.mode}) {core['decode_detect_us']:.1f} us per ping; image {core['image_bytes']} B")
    plains, images = [], []
    for _ in range(max(1, a.repeat)):
        plains.append(run_once(a.scenario, None, not a.no_record, dt))
        images.append(run_once(a.scenario, a.mode, not a.no_record, dt))
    best = lambda runs: max(runs, key=lambda r: r['steps_per_s'])  # noqa: E731
    plain, image = best(plains), best(images)
    pairs = [i['steps_per_s'] / p['steps_per_s'] for p, i in zip(plains, images)]
    rec = 'without' if a.no_record else 'with'
    print(f"plain  : {plain['steps']:6d} steps in {plain['wall']:6.2f} s = {plain['steps_per_s']:7.1f} steps/s, "
          f"{plain['rtf']:.1f}x real time ({a.scenario}, lockstep {rec} the recorder)")
    print(f"image  : {image['steps']:6d} steps in {image['wall']:6.2f} s = {image['steps_per_s']:7.1f} steps/s, "
          f"{image['rtf']:.1f}x real time (--sonar-image {a.mode}; goal >= 20x)")
    print(f"ratio image / plain = {image['steps_per_s'] / plain['steps_per_s']:.3f}; pairs "
          + ' '.join(f'{v:.2f}' for v in pairs) + f' (median {statistics.median(pairs):.2f})'
          + (f"; bags {plain['bag_bytes'] / 1e6:.1f} / {image['bag_bytes'] / 1e6:.1f} MB" if not a.no_record else ''))
    print(json.dumps({'plain': plain, 'image': image, 'pairs': pairs, 'mode': a.mode,
                      'scenario': a.scenario, 'record': not a.no_record}))
    return 0


if __name__ == '__main__':
    sys.exit(main())

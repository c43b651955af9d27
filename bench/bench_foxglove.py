"""What a live Foxglove view costs a lockstep run: the same mission with and without the bridge
and one connected client, alternated in the same invocation (issue 14: goal, at most 10 % slower).

    .venv/bin/python bench/bench_foxglove.py [--repeat 3] [--scenario appendix_a]

Each repetition runs ``remus-sim run SCENARIO`` and twice ``remus-sim run SCENARIO --foxglove 0``,
with the recorder (the default run) and then with ``--no-record``. With the bridge, a WebSocket
client connects as soon as the bridge serves and reads every message it is sent: once subscribed
to every channel, once to the channels the thesis-figure layout shows (docs/foxglove-layout.json:
the 3-D panel's visible topics and ``/tf``, ``/tf_static``, and the plots' topics), as Foxglove
with that layout does. The bridge subscribes to a topic only while a client wants it, so the
second case spares the run the readers and messages nobody looks at. The lockstep rate is the
summary's ``steps_per_s``; printed: medians and their ratios, and the median of the ratios of
runs made one after the other (``paired``: less moved by a load that drifts during the
benchmark). Nothing asserts a time.

``--ring-cpu N`` pins every run's nodes to CPU N (``remus-sim run --cpu N``; the bridge and the
recorder go to the other CPUs) and the client to the other CPUs too, as a Foxglove on another
core or machine would be; by default the client runs wherever the scheduler puts it, the ring's
CPU included.
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

BIN = Path(sys.executable).parent
LAYOUT = Path(__file__).parents[1] / 'docs' / 'foxglove-layout.json'


def layout_topics(layout: dict) -> frozenset[str]:
    """The channels Foxglove subscribes with ``layout``: each 3-D panel's visible topics and the
    transforms, each plot's topics (the part of a path before its first ``.``)."""
    topics = set()
    for key, panel in layout['configById'].items():
        if key.startswith('3D!'):
            topics |= {'/tf', '/tf_static'}
            topics |= {t for t, cfg in panel.get('topics', {}).items() if cfg.get('visible', True)}
        for path in panel.get('paths', []):
            topics.add(path['value'].split('.', 1)[0])
    return frozenset(topics)


def _client(log: Path, stop: threading.Event, counts: list[int], wanted: frozenset[str] | None,
            cpus: set[int] | None) -> None:
    from websockets.sync.client import connect
    if cpus:
        os.sched_setaffinity(0, cpus)  # on Linux, 0 is this thread
    while not stop.is_set():
        text = log.read_text() if log.exists() else ''
        if 'serving' in text:
            port = int(text.split('serving', 1)[1].split('\n', 1)[0].rsplit(':', 1)[1])
            break
        time.sleep(0.01)
    else:
        return
    with connect(f'ws://127.0.0.1:{port}', subprotocols=['foxglove.sdk.v1']) as ws:
        while not stop.is_set():
            try:
                frame = ws.recv(timeout=0.2)
            except TimeoutError:
                continue
            except Exception:
                return
            if isinstance(frame, str):
                doc = json.loads(frame)
                if doc['op'] == 'advertise':
                    ws.send(json.dumps({'op': 'subscribe', 'subscriptions': [
                        {'id': ch['id'], 'channelId': ch['id']} for ch in doc['channels']
                        if wanted is None or ch['topic'] in wanted]}))
            else:
                counts[0] += 1


def one_run(scenario: str, folder: Path, viewer: bool, record: bool,
            wanted: frozenset[str] | None = None, ring_cpu: int | None = None) -> tuple[float, int]:
    """(steps/s of the run, messages the client received); the client subscribes to ``wanted``
    (None: every channel); ``ring_cpu``: the nodes on it, the client off it."""
    stop, counts = threading.Event(), [0]
    argv = [str(BIN / 'remus-sim'), 'run', scenario, '--json', '--run-dir', str(folder),
            *(() if record else ('--no-record',)),
            *(() if ring_cpu is None else ('--cpu', str(ring_cpu)))]
    others = None if ring_cpu is None else os.sched_getaffinity(0) - {ring_cpu}
    thread = None
    if viewer:
        argv += ['--foxglove', '0']
        thread = threading.Thread(target=_client, args=(folder / 'foxglove.log', stop, counts, wanted, others))
        thread.start()
    proc = subprocess.run(argv, capture_output=True, text=True)
    stop.set()
    if thread is not None:
        thread.join()
    if proc.returncode != 0:
        raise SystemExit(f'{" ".join(argv)} failed: {proc.stderr}')
    return float(json.loads((folder / 'summary.json').read_text())['run']['steps_per_s']), counts[0]


def _rates(rates: list[float]) -> str:
    return f'{statistics.median(rates):6.0f} steps/s ({", ".join(f"{v:.0f}" for v in rates)})'


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--repeat', type=int, default=3)
    parser.add_argument('--scenario', default='appendix_a')
    parser.add_argument('--ring-cpu', type=int, default=None, metavar='N',
                        help='the nodes on CPU N, the client on the others')
    args = parser.parse_args()
    if args.ring_cpu is not None and args.ring_cpu not in os.sched_getaffinity(0):
        parser.error(f'--ring-cpu {args.ring_cpu}: not a CPU this process may use '
                     f'({sorted(os.sched_getaffinity(0))})')
    layout = layout_topics(json.loads(LAYOUT.read_text()))
    cases = {'every channel': None, 'layout channels': layout}
    where = '' if args.ring_cpu is None else f', nodes on CPU {args.ring_cpu}, client off it'
    print(f'{args.scenario}, lockstep, median of {args.repeat}, load average '
          f'{os.getloadavg()[0]:.1f}{where}')
    print(f' layout channels: {", ".join(sorted(layout))}')
    for record in (True, False):
        plain: list[float] = []
        viewed: dict[str, list[float]] = {case: [] for case in cases}
        received: dict[str, list[int]] = {case: [] for case in cases}
        with tempfile.TemporaryDirectory() as tmp:
            for i in range(args.repeat):
                plain.append(one_run(args.scenario, Path(tmp) / f'plain{i}', False, record,
                                     ring_cpu=args.ring_cpu)[0])
                for k, (case, wanted) in enumerate(cases.items()):
                    rate, n = one_run(args.scenario, Path(tmp) / f'viewed{i}_{k}', True, record,
                                      wanted, args.ring_cpu)
                    viewed[case].append(rate)
                    received[case].append(n)
        a = statistics.median(plain)
        print(f' {"with the recorder (the default run)" if record else "with --no-record"}')
        print(f'  {"without the bridge":32s}{_rates(plain)}')
        for case, rates in viewed.items():
            paired = statistics.median(v / p for v, p in zip(rates, plain))
            print(f'  {"bridge + client, " + case:32s}{_rates(rates)}   ratio '
                  f'{statistics.median(rates) / a:.2f}, paired {paired:.2f} (goal >= 0.90); '
                  f'{statistics.median(received[case]):.0f} messages')
    print(f' load average at the end {os.getloadavg()[0]:.1f}')


if __name__ == '__main__':
    main()

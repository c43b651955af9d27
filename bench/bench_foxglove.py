"""What a live Foxglove view costs a lockstep run: the same mission with and without the bridge
and one connected client, alternated in the same invocation (issue 14: goal, at most 10 % slower).

    .venv/bin/python bench/bench_foxglove.py [--repeat 3] [--scenario appendix_a]

Each repetition runs ``remus-sim run SCENARIO`` and ``remus-sim run SCENARIO --foxglove 0``,
with the recorder (the default run) and then with ``--no-record``, the latter with a WebSocket client that connects as soon as the bridge serves,
subscribes to every channel and reads every message (as Foxglove does). The lockstep rate is
the summary's ``steps_per_s``; printed: medians and their ratio. Nothing asserts a time.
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


def _client(log: Path, stop: threading.Event, counts: list[int]) -> None:
    from websockets.sync.client import connect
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
                        {'id': ch['id'], 'channelId': ch['id']} for ch in doc['channels']]}))
            else:
                counts[0] += 1


def one_run(scenario: str, folder: Path, viewer: bool, record: bool) -> tuple[float, int]:
    """(steps/s of the run, messages the client received)."""
    stop, counts = threading.Event(), [0]
    argv = [str(BIN / 'remus-sim'), 'run', scenario, '--json', '--run-dir', str(folder),
            *(() if record else ('--no-record',))]
    thread = None
    if viewer:
        argv += ['--foxglove', '0']
        thread = threading.Thread(target=_client, args=(folder / 'foxglove.log', stop, counts))
        thread.start()
    proc = subprocess.run(argv, capture_output=True, text=True)
    stop.set()
    if thread is not None:
        thread.join()
    if proc.returncode != 0:
        raise SystemExit(f'{" ".join(argv)} failed: {proc.stderr}')
    return float(json.loads((folder / 'summary.json').read_text())['run']['steps_per_s']), counts[0]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--repeat', type=int, default=3)
    parser.add_argument('--scenario', default='appendix_a')
    args = parser.parse_args()
    print(f'{args.scenario}, lockstep, median of {args.repeat}, load average {os.getloadavg()[0]:.1f}')
    for record in (True, False):
        plain, viewed, received = [], [], []
        with tempfile.TemporaryDirectory() as tmp:
            for i in range(args.repeat):
                plain.append(one_run(args.scenario, Path(tmp) / f'plain{i}', False, record)[0])
                rate, n = one_run(args.scenario, Path(tmp) / f'viewed{i}', True, record)
                viewed.append(rate)
                received.append(n)
        a, b = statistics.median(plain), statistics.median(viewed)
        what = 'with the recorder (the default run)' if record else 'with --no-record'
        print(f' {what}')
        print(f'  without the bridge            {a:8.0f} steps/s   ({", ".join(f"{v:.0f}" for v in plain)})')
        print(f'  bridge + one client           {b:8.0f} steps/s   ({", ".join(f"{v:.0f}" for v in viewed)})')
        print(f'  ratio                         {b / a:8.2f}   (goal >= 0.90); client received '
              f'{statistics.median(received):.0f} messages')


if __name__ == '__main__':
    main()

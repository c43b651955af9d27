"""Run docker/compose.yaml's services as plain processes, where no container can be started.

The image build's test stage (docker/Dockerfile) has no container engine inside it; this reads
the compose file, runs its ``params`` service's entrypoint and command to the end, starts every
other service that is not behind a profile with its entrypoint, command and environment
(``${VAR:-default}`` interpolated as compose does; volumes, users and networks are not applied:
the paths are the image's own, ``/runs`` included), waits for the ``summary`` service to exit,
then stops the rest with their ``stop_signal``, as ``docker compose up --exit-code-from summary``
does. It checks that every service exited 0 and, with ``--expect FILE``, that the summary JSON
equals FILE's (``remus-sim local --json`` of the same scenario: lockstep is bit-identical).
Exit 0 when all holds, 1 otherwise. The services' output goes to ``--logs DIR``.
"""
from __future__ import annotations

import argparse
import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import yaml

__all__ = ['main']

_VAR = re.compile(r'\$\{(\w+)(?::?-([^}]*))?\}')


def interpolate(value: Any, env: dict[str, str]) -> Any:
    """``${VAR}`` / ``${VAR:-default}`` in every string of ``value``."""
    if isinstance(value, str):
        return _VAR.sub(lambda m: env.get(m.group(1)) or (m.group(2) or ''), value)
    if isinstance(value, list):
        return [interpolate(v, env) for v in value]
    if isinstance(value, dict):
        return {k: interpolate(v, env) for k, v in value.items()}
    return value


def argv_of(service: dict[str, Any]) -> list[str]:
    return [str(a) for a in (service.get('entrypoint') or []) + (service.get('command') or [])]


def env_of(service: dict[str, Any]) -> dict[str, str]:
    return {**os.environ, **{k: str(v) for k, v in (service.get('environment') or {}).items()}}


def start_order(services: dict[str, Any]) -> list[str]:
    """Services without a profile, every one after what it depends on (``params`` first)."""
    todo = [n for n, s in services.items() if not s.get('profiles')]
    order: list[str] = []
    while todo:
        ready = [n for n in todo if all(d in order for d in (services[n].get('depends_on') or {}))]
        if not ready:
            raise ValueError(f'depends_on cycle among {todo}')
        order += ready
        todo = [n for n in todo if n not in ready]
    return order


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    p.add_argument('compose', type=Path)
    p.add_argument('--logs', type=Path, required=True, metavar='DIR')
    p.add_argument('--expect', type=Path, default=None, metavar='FILE')
    p.add_argument('--timeout', type=float, default=300.0, metavar='S')
    args = p.parse_args(argv)
    doc = interpolate(yaml.safe_load(args.compose.read_text(encoding='utf-8')), dict(os.environ))
    services: dict[str, Any] = doc['services']
    args.logs.mkdir(parents=True, exist_ok=True)
    order = start_order(services)
    print(f'compose_smoke: services in start order: {", ".join(order)}', flush=True)
    one_shot = services['params']
    cmd = argv_of(one_shot)
    print(f'compose_smoke: params: {" ".join(cmd)}', flush=True)
    done = subprocess.run(cmd, env=env_of(one_shot), check=False)
    if done.returncode != 0:
        print(f'compose_smoke: params exited {done.returncode}', flush=True)
        return 1
    procs: dict[str, subprocess.Popen[bytes]] = {}
    t0 = time.monotonic()
    for name in order:
        if name == 'params':
            continue
        cmd = argv_of(services[name])
        print(f'compose_smoke: start {name}: {" ".join(cmd)}', flush=True)
        log = open(args.logs / f'{name}.log', 'wb')
        procs[name] = subprocess.Popen(cmd, env=env_of(services[name]), stdout=log,
                                       stderr=subprocess.STDOUT, start_new_session=True)
    ok = True
    while procs['summary'].poll() is None:  # as the launcher: a node that dies fails the run
        dead = [n for n, proc in procs.items() if proc.poll() is not None]
        if dead:
            print(f'compose_smoke: {dead[0]} exited {procs[dead[0]].returncode} before the summary',
                  flush=True)
            ok = False
            break
        if time.monotonic() - t0 > args.timeout:
            print(f'compose_smoke: summary did not exit within {args.timeout:g} s', flush=True)
            ok = False
            break
        time.sleep(0.1)
    wall = time.monotonic() - t0
    for name, proc in procs.items():  # compose stops them all at once, with each stop_signal
        if proc.poll() is None:
            sig = getattr(signal, services[name].get('stop_signal', 'SIGTERM'))
            proc.send_signal(sig)
    for name, proc in procs.items():
        try:
            proc.wait(timeout=10.0)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
            print(f'compose_smoke: {name} did not stop within 10 s; killed', flush=True)
            ok = False
        print(f'compose_smoke: {name} exited {proc.returncode}', flush=True)
        ok = ok and proc.returncode == 0
    summary_lines = (args.logs / 'summary.log').read_text(encoding='utf-8', errors='replace').splitlines()
    got = next((json.loads(s) for s in reversed(summary_lines) if s.startswith('{')), None)
    print(f'compose_smoke: {wall:.1f} s from the first node start to the summary', flush=True)
    print(f'compose_smoke: summary: {json.dumps(got)}', flush=True)
    if args.expect is not None:
        want = json.loads(args.expect.read_text(encoding='utf-8'))
        same = got == want
        print(f'compose_smoke: summary equals {args.expect}: {same}', flush=True)
        ok = ok and same
    if not ok:
        for name in procs:
            text = (args.logs / f'{name}.log').read_text(encoding='utf-8', errors='replace')
            print(f'--- last lines of {name}.log ---\n' + '\n'.join(text.splitlines()[-15:]), flush=True)
    print(f'compose_smoke: {"PASS" if ok else "FAIL"}', flush=True)
    return 0 if ok else 1


if __name__ == '__main__':
    sys.exit(main())

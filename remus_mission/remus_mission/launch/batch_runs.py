"""Many node-suite runs, K at a time: the process half of ``remus-sim run-batch``.

Each run is one worker process (``python -m remus_mission.launch.batch_runs REQUEST.yaml``)
that does what ``remus-sim run`` does for one scenario: it claims a free ROS domain
(:func:`.domain.acquire_domain`) and, in lockstep, a CPU no other run holds
(:func:`.cpu.pin_nodes`), starts the suite with :func:`.orchestrate.execute` into its run folder
and writes ``batch_result.json`` there. A worker per run, not one launcher thread per run: the
launcher forks the nodes (``--spawn fork``), which is safe only from a single-threaded process
(:mod:`.fork`), and a run that crashes its worker takes nothing else down. :func:`run_suites`
keeps ``jobs`` workers going; the claims are the same lock files two ``remus-sim run`` s use, so
a batch also keeps clear of runs started by hand.

A foreign autopilot (``autopilot_cmd``) replaces remus-autopilot: the suite runs without it and
the command is one more required process of the run (``/bin/sh -c CMD`` under a small
supervisor, :func:`foreign_main`, in its own session; ``autopilot_cmd.log``), with the run's environment: the ROS wheels' library path kept,
``ROS_DOMAIN_ID`` the run's, localhost-only discovery, ``REMUS_SIM_RUN_DIR`` the run folder.
It is stopped with the nodes; if it exits before the mission ends the run fails naming it.
"""
from __future__ import annotations

import contextlib
import json
import os
import signal
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Mapping, Sequence

import yaml

from ..results import json_ready
from ..scenario import scenario_from_mapping
from .cpu import free_cpus, pin_nodes
from .domain import acquire_domain
from .node_params import NODE_NAMES
from .orchestrate import RunPlan, execute, summarize_run
from .procs import ProcessSpec, tail
from .recorder_spec import recorder_process

__all__ = ['AUTOPILOT_CMD', 'RESULT_FILE', 'WORKER_MODULE', 'SuiteRequest', 'foreign_main', 'free_cpus',
           'run_one', 'run_suites']

RESULT_FILE = 'batch_result.json'
AUTOPILOT_CMD = 'autopilot_cmd'
"""Process (and log) name of a run's foreign autopilot."""
WORKER_MODULE = 'remus_mission.launch.batch_runs'
"""This module, run as a worker (``python -m``) and as a foreign autopilot's supervisor."""


@dataclass(frozen=True)
class SuiteRequest:
    """One run: the resolved scenario (``scenario``: plain data, ``source`` its file for error
    messages), its folder and how to run it (``remus-sim run``'s options of the same names)."""

    scenario: Mapping[str, Any]
    source: str
    run_dir: Path
    mode: str = 'lockstep'
    timeout: float = 10.0
    wall_limit: float | None = None
    autopilot_cmd: str | None = None
    record: bool = False
    pin: bool = True
    spawn: str = 'fork'


def run_one(req: SuiteRequest) -> dict[str, Any]:
    """Run one suite to its end (in this process, which must have one thread); its result as
    written to ``RESULT_FILE``: ``ok``, ``failed``, ``message``, ``outcome`` (mission.json),
    ``domain_id``, ``cpus``, ``wall``, ``exit_codes``, ``warnings``."""
    scenario = scenario_from_mapping(req.scenario, req.source)
    lockstep = req.mode == 'lockstep'
    with contextlib.ExitStack() as claims:
        pinning = pin_nodes(None, pin=req.pin, lockstep=lockstep)
        for held in pinning.claims:
            claims.callback(held.release)
        lock = acquire_domain()
        claims.callback(lock.release)
        own = req.autopilot_cmd is None
        nodes = tuple(n for n in NODE_NAMES if own or n != 'autopilot')
        extra: list[ProcessSpec] = []
        if req.record:
            extra.append(recorder_process(scenario, req.run_dir, req.run_dir / 'run.mcap',
                                          mode=req.mode, clock_period=None,  # type: ignore[arg-type]
                                          timeout=req.timeout, own_autopilot=own,
                                          absent=[] if own else ['remus-autopilot']))
        if req.autopilot_cmd is not None:
            extra.append(ProcessSpec(AUTOPILOT_CMD, (sys.executable, '-m', WORKER_MODULE,
                                                     '--foreign', req.autopilot_cmd),
                                     env={'ROS_DOMAIN_ID': str(lock.domain_id),
                                          'REMUS_SIM_RUN_DIR': str(req.run_dir.resolve())}))
        plan = RunPlan(scenario=scenario, run_dir=req.run_dir, domain_id=lock.domain_id,
                       mode=req.mode, nodes=nodes, extra=tuple(extra),  # type: ignore[arg-type]
                       timeout=req.timeout, cpus=pinning.cpus, wall_limit=req.wall_limit,
                       spawn=req.spawn)  # type: ignore[arg-type]
        result = execute(plan)
    doc: dict[str, Any] = {
        'ok': result.ok, 'failed': result.failed, 'message': result.message,
        'outcome': result.outcome, 'domain_id': lock.domain_id,
        'cpus': list(pinning.cpus) if pinning.cpus else None, 'wall': result.wall,
        'exit_codes': result.exit_codes, 'warnings': list(result.warnings),
        'interrupted': result.interrupted}
    if result.ok and result.outcome is not None:  # the summary `remus-sim run` writes
        metrics = summarize_run(scenario, req.run_dir, result.outcome)
        summary = {'scenario': scenario.name, 'mode': scenario.mode, **metrics.as_json(),
                   'run': {k: doc[k] for k in ('domain_id', 'cpus', 'wall', 'exit_codes')}}
        (req.run_dir / 'summary.json').write_text(json.dumps(json_ready(summary), indent=2),
                                                  encoding='utf-8')
    (req.run_dir / RESULT_FILE).write_text(json.dumps(json_ready(doc), indent=1), encoding='utf-8')
    return doc


def _request_file(req: SuiteRequest) -> Path:
    path = req.run_dir / 'batch_request.yaml'
    data = {**req.__dict__, 'scenario': dict(req.scenario), 'run_dir': str(req.run_dir)}
    path.write_text(yaml.safe_dump(data, sort_keys=False), encoding='utf-8')
    return path


def _read_request(path: Path) -> SuiteRequest:
    data = yaml.safe_load(path.read_text(encoding='utf-8'))
    data['run_dir'] = Path(data['run_dir'])
    return SuiteRequest(**data)


def _finished(req: SuiteRequest, code: int | None) -> dict[str, Any]:
    """The worker's result file, or a failure naming its exit code and its log's last line."""
    try:
        doc: dict[str, Any] = json.loads((req.run_dir / RESULT_FILE).read_text(encoding='utf-8'))
        return doc
    except (OSError, ValueError):
        last = tail(req.run_dir / 'batch_worker.log', 1).strip()
        return {'ok': False, 'failed': 'worker', 'outcome': None, 'interrupted': False,
                'message': f'the run\'s worker exited with code {code} without a result'
                           + (f': {last}' if last else '')}


def run_suites(requests: Sequence[SuiteRequest], *, jobs: int,
               done: Callable[[int, dict[str, Any]], None] | None = None,
               poll: float = 0.05) -> list[dict[str, Any]]:
    """Run every request, ``jobs`` workers at a time, in order of ``requests``; each one's
    :func:`run_one` result (``done(index, result)`` as each ends). Ctrl-C stops every worker (each
    stops its suite) and is raised again."""
    results: dict[int, dict[str, Any]] = {}
    live: dict[int, subprocess.Popen[bytes]] = {}
    pending = list(range(len(requests)))
    try:
        while pending or live:
            while pending and len(live) < jobs:
                k = pending.pop(0)
                req = requests[k]
                req.run_dir.mkdir(parents=True, exist_ok=True)
                with open(req.run_dir / 'batch_worker.log', 'wb') as log:
                    live[k] = subprocess.Popen(
                        [sys.executable, '-m', WORKER_MODULE,
                         str(_request_file(req))], stdin=subprocess.DEVNULL, stdout=log,
                        stderr=subprocess.STDOUT)
            for k, p in list(live.items()):
                if p.poll() is not None:
                    del live[k]
                    results[k] = _finished(requests[k], p.returncode)
                    if done is not None:
                        done(k, results[k])
            time.sleep(poll)
    except KeyboardInterrupt:
        for p in live.values():
            p.send_signal(signal.SIGINT)
        for p in live.values():
            p.wait()
        raise
    return [results[k] for k in range(len(requests))]


def foreign_main(cmd: str) -> int:
    """Run ``/bin/sh -c CMD`` in this process group until it exits: its exit code, except that
    once this process got SIGINT or SIGTERM (the launcher stopping the run signals the whole
    group, the command included) its end is the stop asked for, exit 0 whatever the shell says
    (a shell killed by the SIGINT its command handled exits -2). A command that ends on its
    own, before the run stops it, keeps its code: the run fails naming it."""
    stopping = []

    def stop(signum: int, frame: Any) -> None:
        stopping.append(signum)

    signal.signal(signal.SIGINT, stop)
    signal.signal(signal.SIGTERM, stop)
    child = subprocess.Popen(['/bin/sh', '-c', cmd], stdin=subprocess.DEVNULL)
    code = child.wait()
    if stopping:
        return 0
    return code if code >= 0 else 128 - code


def main(argv: Sequence[str] | None = None) -> int:
    """The worker: run the request file ``argv[0]``; exit 0 once its result is written. With
    ``--foreign CMD``: a run's foreign autopilot (:func:`foreign_main`)."""
    # a shell's background job has SIGINT ignored, and so would the nodes (see cli/run.py)
    signal.signal(signal.SIGINT, signal.default_int_handler)
    args = list(sys.argv[1:] if argv is None else argv)
    if len(args) == 2 and args[0] == '--foreign':
        return foreign_main(args[1])
    if len(args) != 1:
        print('usage: python -m remus_mission.launch.batch_runs REQUEST.yaml', file=sys.stderr)
        return 2
    try:
        run_one(_read_request(Path(args[0])))
    except KeyboardInterrupt:
        return 130
    return 0


if __name__ == '__main__':
    sys.exit(main())

"""``remus-sim batch`` on a Dask cluster, as ratios measured in the same run.

    .venv/bin/python bench/bench_cluster.py [--runs 1600] [--chunk 200] [--repeat 3]

Starts two real clusters on 127.0.0.1 (``dask scheduler`` + ``dask worker --nworkers 1
--nthreads 1`` processes): one with one worker, one with two. Each repeat then runs the same
plan (Appendix A, random fields, ``--runs`` runs in chunks of ``--chunk``) three ways,
interleaved so a change in the machine's load falls on all three:

1. the local executor on 2 processes (``run_batch(workers=2)``: today's default on this machine);
2. the cluster with 1 worker;
3. the cluster with 2 workers.

Printed: the median and the fastest wall time of each, and two ratios from each: the speed-up of
two workers over one (goal >= 1.8 on two cores) and the cluster's time over the local
executor's on the same work (goal <= 1.05), and the same ratios taken repeat by repeat (the
three cases of a repeat ran within a minute of each other) with their median. Also the CPU seconds each case used (the workers,
the scheduler and this process), which a busy machine moves far less than wall time: their
ratio is the cluster's overhead in work, whatever the load. The cluster workers are warmed by one small batch first (a cluster
serves many batches; its start-up is not the batch's), while the local pool is started anew by
every batch, as ``remus-sim batch`` does. Every result is checked to be the same rows as the first.
The load average is printed before and after: on a shared machine it moves every figure.
Nothing here asserts a time.
"""
from __future__ import annotations

import argparse
import os
import resource
import signal
import socket
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import psutil
from distributed import Client

from remus_mission.analysis.batch import make_plan, run_batch
from remus_mission.analysis.executors import DaskExecutor
from remus_mission.analysis.fields import FieldSpec
from remus_mission.scenario import find_scenario, load_scenario


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(('127.0.0.1', 0))
        return s.getsockname()[1]


def start_cluster(n: int, logs: Path) -> tuple[str, list[subprocess.Popen]]:
    """A scheduler and ``n`` single-threaded workers, each in its own session; waits for them."""
    address = f'tcp://127.0.0.1:{_free_port()}'
    procs = []

    def spawn(name: str, argv: list[str]) -> None:
        with open(logs / f'{name}.log', 'wb') as log:
            procs.append(subprocess.Popen([sys.executable, '-m', *argv], stdout=log,
                                          stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                          start_new_session=True))
    spawn(f'scheduler{n}', ['distributed.cli.dask_scheduler', '--host', '127.0.0.1', '--port',
                            address.rsplit(':', 1)[1], '--no-dashboard'])
    try:
        for k in range(n):
            spawn(f'worker{n}-{k}', ['distributed.cli.dask_worker', address, '--host', '127.0.0.1',
                                     '--nworkers', '1', '--nthreads', '1', '--no-dashboard'])
        with Client(address, timeout=60) as client:
            client.wait_for_workers(n, timeout=120)
    except BaseException:
        stop(procs)
        raise
    return address, procs


def cluster_pids(address: str, procs: list[subprocess.Popen]) -> list[int]:
    """The worker processes (under their nannies) and the scheduler: where a batch's CPU goes."""
    with Client(address, timeout=60) as client:
        return list(client.run(os.getpid).values()) + [procs[0].pid]


def cpu_of(pids: list[int]) -> float:
    """CPU seconds used so far by ``pids``, this process and its reaped children (a local pool)."""
    own = resource.getrusage(resource.RUSAGE_SELF)
    kids = resource.getrusage(resource.RUSAGE_CHILDREN)
    total = own.ru_utime + own.ru_stime + kids.ru_utime + kids.ru_stime
    for pid in pids:
        t = psutil.Process(pid).cpu_times()
        total += t.user + t.system
    return total


def stop(procs: list[subprocess.Popen]) -> None:
    for p in reversed(procs):
        if p.poll() is None:
            p.terminate()
    for p in procs:
        try:
            p.wait(timeout=10)
        except subprocess.TimeoutExpired:
            pass
        try:
            os.killpg(p.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        p.wait()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('--runs', type=int, default=1600, help='runs per batch (default 1600)')
    ap.add_argument('--chunk', type=int, default=200,
                    help='runs per chunk (default 200: 8 chunks, an even split on 2 workers)')
    ap.add_argument('--repeat', type=int, default=3, help='interleaved repeats (medians)')
    ap.add_argument('--seed', type=int, default=11)
    args = ap.parse_args()

    print(f'machine: {os.cpu_count()} cores, load average {" ".join(f"{x:.2f}" for x in os.getloadavg())}; '
          f'Appendix A, {args.runs} runs in chunks of {args.chunk}, random fields '
          f'{FieldSpec().describe()}; {time.strftime("%Y-%m-%d %H:%M")}')
    plan = make_plan(load_scenario(find_scenario('appendix_a')), [], FieldSpec(), runs=args.runs,
                     seed=args.seed)
    with tempfile.TemporaryDirectory() as tmp:
        a1, p1 = start_cluster(1, Path(tmp))
        p2: list[subprocess.Popen] = []
        try:
            a2, p2 = start_cluster(2, Path(tmp))
            warm = make_plan(load_scenario(find_scenario('appendix_a')), [], FieldSpec(), runs=4,
                             seed=0)
            for a in (a1, a2):
                run_batch(warm, chunk=1, executor=DaskExecutor(a))
            pids1, pids2 = cluster_pids(a1, p1), cluster_pids(a2, p2)
            cases = {'local executor, 2 processes': (lambda: run_batch(plan, workers=2, chunk=args.chunk), []),
                     'dask cluster, 1 worker': (lambda: run_batch(
                         plan, chunk=args.chunk, executor=DaskExecutor(a1)), pids1),
                     'dask cluster, 2 workers': (lambda: run_batch(
                         plan, chunk=args.chunk, executor=DaskExecutor(a2)), pids2)}
            times: dict[str, list[float]] = {k: [] for k in cases}
            cpus: dict[str, list[float]] = {k: [] for k in cases}
            reference = None
            same = True
            for r in range(args.repeat):
                for name, (fn, pids) in cases.items():
                    t0, c0 = time.perf_counter(), cpu_of(pids)
                    rows = fn()
                    times[name].append(time.perf_counter() - t0)
                    cpus[name].append(cpu_of(pids) - c0)
                    reference = rows if reference is None else reference
                    same = same and rows == reference
                print(f'  repeat {r + 1}: ' + ', '.join(f'{t[-1]:.1f} s' for t in times.values())
                      + f'  (load {os.getloadavg()[0]:.2f})')
        finally:
            stop(p1 + p2)

    med = {k: statistics.median(v) for k, v in times.items()}
    best = {k: min(v) for k, v in times.items()}
    cpu = {k: statistics.median(v) for k, v in cpus.items()}
    print(f'\n{"case":32s} {"median s":>9s} {"best s":>7s} {"CPU s":>6s}   all repeats (wall s)')
    for k, v in times.items():
        print(f'{k:32s} {med[k]:9.2f} {best[k]:7.2f} {cpu[k]:6.1f}   ' + ' '.join(f'{t:.2f}' for t in v))
    for label, t in (('median', med), ('fastest', best)):
        one, two, local = (t['dask cluster, 1 worker'], t['dask cluster, 2 workers'],
                           t['local executor, 2 processes'])
        print(f'{label:8s} speed-up, 2 workers over 1: {one / two:.2f}x (goal >= 1.8); cluster '
              f'time / local executor: {two / local:.3f} (goal <= 1.05)')
    pair = list(zip(times['dask cluster, 1 worker'], times['dask cluster, 2 workers'],
                    times['local executor, 2 processes']))
    print(f'per repeat (the three cases side by side in time), median of the ratios: speed-up '
          f'{statistics.median(a / b for a, b, _ in pair):.2f}x; cluster / local '
          f'{statistics.median(b / c for _, b, c in pair):.3f}')
    print(f'CPU seconds, cluster (2 workers) / local executor: '
          f'{cpu["dask cluster, 2 workers"] / cpu["local executor, 2 processes"]:.3f}; '
          f'2 workers / 1 worker: {cpu["dask cluster, 2 workers"] / cpu["dask cluster, 1 worker"]:.3f}')
    print(f'rows identical across every case and repeat: {"yes" if same else "NO"}')
    print(f'load average now {" ".join(f"{x:.2f}" for x in os.getloadavg())}')


if __name__ == '__main__':
    main()

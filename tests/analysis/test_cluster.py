"""`remus-sim batch --executor dask`: a real scheduler and worker processes on 127.0.0.1 give the
local executor's CSV and summary byte for byte, also when a worker is killed mid-batch."""
import json
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytestmark = pytest.mark.leaves_threads

from remus_mission.analysis.batch import make_plan, run_batch, summarize_rows, write_rows
from remus_mission.analysis.executors import DaskExecutor, ExecutorError
from remus_mission.analysis.fields import FieldSpec
from remus_mission.cli import main as cli
from remus_mission.scenario import find_scenario, load_scenario

distributed = pytest.importorskip('distributed')

RUNS, CHUNK, SEED = 200, 40, 7
"""200 Appendix A runs in five chunks of 40: a few seconds on two cores, several chunks each."""
ARGS = ['batch', '--runs', str(RUNS), '--chunk', str(CHUNK), '--seed', str(SEED), '--no-progress']
ELAPSED = ('elapsed_s',)
"""Summary fields that are wall time, not results."""


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(('127.0.0.1', 0))
        return s.getsockname()[1]


class Cluster:
    """A scheduler and ``n`` single-threaded worker processes (no nanny, so a SIGKILL loses the
    worker for good), each in its own session; :meth:`stop` leaves no process behind."""

    def __init__(self, n: int, logs: Path) -> None:
        self.address = f'tcp://127.0.0.1:{_free_port()}'
        self.procs: list[subprocess.Popen] = []
        self.logs = logs
        self._start('scheduler', ['distributed.cli.dask_scheduler', '--host', '127.0.0.1',
                                  '--port', self.address.rsplit(':', 1)[1], '--no-dashboard'])
        try:
            self.workers = [self._start(f'worker{k}', [
                'distributed.cli.dask_worker', self.address, '--host', '127.0.0.1', '--nworkers',
                '1', '--nthreads', '1', '--no-nanny', '--no-dashboard', '--name', f'w{k}'])
                for k in range(n)]
            with distributed.Client(self.address, timeout=60) as client:
                if n:
                    client.wait_for_workers(n, timeout=60)
                self.worker_pids = client.run(os.getpid)
        except BaseException:
            self.stop()
            raise

    def _start(self, name: str, argv: list[str]) -> subprocess.Popen:
        log = open(self.logs / f'{name}.log', 'wb')
        proc = subprocess.Popen([sys.executable, '-m', *argv], stdout=log, stderr=subprocess.STDOUT,
                                stdin=subprocess.DEVNULL, start_new_session=True)
        log.close()
        self.procs.append(proc)
        return proc

    def stop(self) -> None:
        for proc in reversed(self.procs):
            if proc.poll() is None:
                proc.terminate()
        deadline = time.monotonic() + 15
        for proc in self.procs:
            try:
                proc.wait(timeout=max(0.1, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                pass
            try:
                os.killpg(proc.pid, signal.SIGKILL)  # the session: anything the process started
            except ProcessLookupError:
                pass
            proc.wait()


@pytest.fixture
def start_cluster(tmp_path_factory):
    """``start_cluster(n)`` -> a running :class:`Cluster`, stopped at the test's end."""
    made: list[Cluster] = []

    def start(n: int) -> Cluster:
        made.append(Cluster(n, tmp_path_factory.mktemp('cluster')))
        return made[-1]
    yield start
    for c in made:
        c.stop()
    assert all(p.poll() is not None for c in made for p in c.procs)


def _results(folder: Path) -> tuple[str, dict]:
    doc = json.loads((folder / 'summary.json').read_text())
    for key in ELAPSED:
        doc.pop(key)
    return (folder / 'rows.csv').read_text(), doc


def _batch(folder: Path, *extra: str) -> tuple[str, dict]:
    folder.mkdir()
    assert cli(ARGS + ['--out', str(folder / 'rows.csv'), '--summary', str(folder / 'summary.json'),
                       *extra]) == 0
    return _results(folder)


@pytest.fixture(scope='module')
def local(tmp_path_factory):
    """The reference: the CSV text and summary of the local executor on two processes."""
    return _batch(tmp_path_factory.mktemp('local') / 'run', '--workers', '2')


def test_two_workers_on_a_real_cluster_give_the_local_csv_and_summary(tmp_path, start_cluster, local):
    cluster = start_cluster(2)
    csv_text, summary = _batch(tmp_path / 'dask', '--executor', 'dask', '--scheduler', cluster.address)
    assert csv_text.count('\n') == RUNS + 1
    assert csv_text == local[0]
    assert summary == local[1]
    assert json.dumps(summary, sort_keys=True) == json.dumps(local[1], sort_keys=True)


class Backwards:
    """An executor that finishes the chunks last first and returns made-up rows (no simulation)."""

    def map_unordered(self, fn, jobs):
        for i in reversed(range(len(jobs))):
            _, c, first, last = jobs[i]
            yield i, [{'run': c * 1000 + k} for k in range(first, last)]


def test_chunks_finishing_in_any_order_are_put_back_in_row_order_and_counted_as_they_come():
    plan = make_plan(load_scenario(find_scenario('appendix_a')), [], FieldSpec(), runs=10, seed=0)
    seen = []
    rows = run_batch(plan, chunk=3, progress=lambda done, total: seen.append((done, total)),
                     executor=Backwards())
    assert [r['run'] for r in rows] == list(range(10))
    assert seen == [(1, 10), (4, 10), (7, 10), (10, 10)]  # the short last chunk came first


class Forgetful(Backwards):
    """An executor that drops the first chunk."""

    def map_unordered(self, fn, jobs):
        yield from ((i, part) for i, part in super().map_unordered(fn, jobs) if i)


def test_an_executor_that_loses_a_chunk_is_an_error_not_a_short_csv():
    plan = make_plan(load_scenario(find_scenario('appendix_a')), [], FieldSpec(), runs=10, seed=0)
    with pytest.raises(RuntimeError, match=r'Forgetful returned no rows for chunks \[0\]'):
        run_batch(plan, chunk=3, executor=Forgetful())


def test_a_worker_killed_mid_batch_has_its_chunks_rerun_and_the_result_is_unchanged(
        tmp_path, start_cluster, local):
    cluster = start_cluster(2)
    plan = make_plan(load_scenario(find_scenario('appendix_a')), [], FieldSpec(), runs=RUNS, seed=SEED)
    victim = cluster.workers[0]
    victim_address = next(a for a, pid in cluster.worker_pids.items() if pid == victim.pid)
    seen: list[int] = []
    lost: list[tuple] = []

    def kill_on_first_chunk(done: int, total: int) -> None:
        seen.append(done)
        if len(seen) == 1:  # the other chunks are queued or running on both workers
            lost.extend(observer.processing(workers=[victim_address])[victim_address])
            os.kill(victim.pid, signal.SIGKILL)

    with distributed.Client(cluster.address, timeout=10) as observer:
        rows = run_batch(plan, chunk=CHUNK, progress=kill_on_first_chunk,
                         executor=DaskExecutor(cluster.address, timeout=30))
    assert victim.wait(timeout=10) == -signal.SIGKILL
    assert lost, 'the killed worker was running no chunk: nothing was retried'
    assert len(seen) == RUNS // CHUNK and seen[-1] == RUNS  # every chunk reported once
    write_rows(tmp_path / 'rows.csv', rows, plan.sweeps)
    assert (tmp_path / 'rows.csv').read_text() == local[0]
    assert json.loads(json.dumps(summarize_rows(rows, plan))) == local[1]['combinations']
    with distributed.Client(cluster.address, timeout=10) as client:
        assert len(client.scheduler_info()['workers']) == 1


def test_a_scheduler_that_does_not_answer_is_one_line_exit_2_within_the_timeout(tmp_path):
    port = _free_port()  # closed: nothing listens on it
    t0 = time.monotonic()
    proc = subprocess.run([sys.executable, '-m', 'remus_mission.cli', *ARGS, '--out',
                           str(tmp_path / 'x.csv'), '--executor', 'dask', '--scheduler',
                           f'tcp://127.0.0.1:{port}', '--scheduler-timeout', '2'],
                          capture_output=True, text=True, timeout=60)
    took = time.monotonic() - t0
    assert proc.returncode == 2
    assert proc.stderr.splitlines() == [
        f'remus-sim batch: error: no Dask scheduler answered at tcp://127.0.0.1:{port} within 2 s '
        '(--scheduler-timeout)']
    assert 2 <= took < 2 + 8  # the timeout, plus interpreter and import start-up
    assert not (tmp_path / 'x.csv').exists()


def test_a_scheduler_without_workers_is_one_line_naming_the_command_to_start_one(
        tmp_path, capsys, start_cluster):
    cluster = start_cluster(0)
    assert cli(ARGS + ['--out', str(tmp_path / 'x.csv'), '--executor', 'dask', '--scheduler',
                       cluster.address, '--scheduler-timeout', '1']) == 2
    err = capsys.readouterr().err.strip()
    assert err == (f'remus-sim batch: error: the Dask scheduler at {cluster.address} has no worker '
                   f'after 1 s; start one: dask worker {cluster.address}')


def test_without_a_scheduler_a_local_cluster_gives_the_local_result(tmp_path, local):
    csv_text, summary = _batch(tmp_path / 'lc', '--executor', 'dask', '--workers', '2')
    assert (csv_text, summary) == local


@pytest.mark.parametrize('extra, message', [
    (['--scheduler', 'tcp://127.0.0.1:8786'], '--scheduler needs --executor dask'),
    (['--executor', 'dask', '--scheduler', 'tcp://127.0.0.1:8786', '--workers', '2'],
     'with --scheduler the workers are'),
    (['--executor', 'dask', '--scheduler-timeout', '0'], '--scheduler-timeout must be > 0'),
])
def test_cluster_options_that_do_not_fit_are_usage_errors(tmp_path, capsys, extra, message):
    assert cli(ARGS + ['--out', str(tmp_path / 'x.csv'), *extra]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith('remus-sim batch: error: ') and message in err and '\n' not in err


def test_without_dask_installed_the_error_says_what_to_install(tmp_path, capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, 'distributed', None)  # import distributed -> ImportError
    assert cli(ARGS + ['--out', str(tmp_path / 'x.csv'), '--executor', 'dask']) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith('remus-sim batch: error: --executor dask needs dask.distributed')
    assert "pip install 'remus_mission[cluster]'" in err and '\n' not in err
    with pytest.raises(ExecutorError, match='not installed'):
        list(DaskExecutor().map_unordered(abs, [1]))


def test_the_cli_does_not_import_dask_unless_asked():
    code = ('import sys; from remus_mission.cli import main; '
            "main(['batch', '--runs', '1', '--chunk', '1', '--no-progress', '--workers', '1', "
            "'--field', 'none', '--out', sys.argv[1], '--force']); "
            "print(sorted(m for m in sys.modules if m.split('.')[0] in ('dask', 'distributed')))")
    out = subprocess.run([sys.executable, '-c', code, os.devnull], capture_output=True, text=True,
                         timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip().splitlines()[-1] == '[]'

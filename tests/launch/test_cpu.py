"""The CPU a lockstep run's nodes share: the least busy one no other run holds, none when all are held.

CPU numbers here are far above any real one, so these claims never meet a real run's.
"""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from remus_mission.launch.cpu import acquire_cpu, idle_ticks, least_busy_first

STAT = """cpu  900 0 300 5000 40 0 10 0 0 0
cpu0 500 0 100 2000 20 0 5 0 0 0
cpu1 400 0 200 3000 20 0 5 0 0 0
intr 12345 0 0
ctxt 6789
"""
FAKE = [4090, 4091, 4092]


def stat_file(tmp_path: Path, idle: dict[int, int]) -> Path:
    """A /proc/stat listing the FAKE CPUs with these idle ticks (iowait 5 each)."""
    lines = ['cpu  0 0 0 0 0 0 0 0 0 0'] + [f'cpu{n} 1 0 1 {t} 5 0 0 0 0 0' for n, t in idle.items()]
    path = tmp_path / 'stat'
    path.write_text('\n'.join(lines) + '\nctxt 1\n')
    return path


def test_idle_ticks_are_idle_plus_iowait_of_each_numbered_cpu():
    assert idle_ticks(STAT) == {0: 2020, 1: 3020}


def test_the_cpu_that_idled_most_comes_first_and_ties_go_to_the_higher_number():
    before = {0: 100, 1: 100, 2: 100}
    assert least_busy_first([0, 1, 2], before, {0: 190, 1: 120, 2: 190}) == [2, 0, 1]
    assert least_busy_first([0, 1], {}, {}) == [1, 0]


def test_a_run_takes_the_idlest_free_cpu_and_a_second_run_another(tmp_path):
    stat = stat_file(tmp_path, {4090: 500, 4091: 100, 4092: 300})  # unchanged between samples: a tie
    first = acquire_cpu(FAKE[:2], stat, sample=0.0)
    second = acquire_cpu(FAKE[:2], stat, sample=0.0)
    assert first is not None and second is not None
    try:
        assert (first.cpu, second.cpu) == (4091, 4090)
        assert acquire_cpu(FAKE[:2], stat, sample=0.0) is None  # both held: the run goes unpinned
    finally:
        first.release()
        second.release()
    again = acquire_cpu(FAKE[:2], Path('/nonexistent/stat'), sample=0.0)  # no /proc: by number
    assert again is not None and again.cpu == 4091
    again.release()


def test_the_idle_time_gained_while_sampling_decides(tmp_path):
    stat = stat_file(tmp_path, {4090: 0, 4091: 0, 4092: 0})

    class Growing:  # the second read shows CPU 4090 idling most
        reads = 0

        def read_text(self, encoding: str) -> str:
            self.reads += 1
            text = stat.read_text()
            return text if self.reads == 1 else text.replace('cpu4090 1 0 1 0', 'cpu4090 1 0 1 90')

    held = acquire_cpu(FAKE, Growing(), sample=0.0)  # type: ignore[arg-type]
    assert held is not None and held.cpu == 4090
    held.release()


@pytest.mark.parametrize('args, says', [
    (['--cpu', '0', '--no-pin'], 'not allowed with argument'),
    (['--cpu', '4090'], '--cpu 4090: this process may only use CPUs'),
])
def test_bad_pinning_is_refused_before_anything_runs(tmp_path, args, says):
    bin_dir = Path(sys.executable).parent
    run_dir = tmp_path / 'run'
    proc = subprocess.run([str(bin_dir / 'remus-sim'), 'run', *args, '--run-dir', str(run_dir)],
                          capture_output=True, text=True, timeout=60, env=dict(os.environ))
    assert proc.returncode == 2 and says in proc.stderr, proc.stderr
    assert not run_dir.exists()

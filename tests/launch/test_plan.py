"""The launcher's plan, without starting anything: who lags, where each process is pinned,
what the dynamics is told, and the order processes are stopped in."""
from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import pytest

import yaml

from remus_dynamics.run_params import LockstepParams, RunParams
from remus_mission.launch.orchestrate import RunPlan, cpus_for, lagging, node_specs, participants
from remus_mission.launch.procs import ProcessSpec, start, stop_all
from remus_mission.scenario import find_scenario, load_scenario

RECORDER = ProcessSpec('recorder', ('true',), participant='recorder', lag=32, stop_first=True)
LOGGER = ProcessSpec('logger', ('true',), participant='logger', lag=8)


def plan(tmp_path: Path, **kw) -> RunPlan:
    return RunPlan(load_scenario(find_scenario('appendix_a')), tmp_path, 5, **kw)


def test_lagging_participants_and_the_smallest_lag_are_passed_on_in_lockstep_only(tmp_path):
    p = plan(tmp_path, extra=(RECORDER, LOGGER))
    assert participants(p) == ['mission', 'recorder', 'logger']
    assert lagging(p) == (['recorder', 'logger'], 8)
    realtime = plan(tmp_path, extra=(RECORDER,), mode='realtime')
    assert participants(realtime) == ['recorder'] and lagging(realtime) == ([], 0)


def test_a_lagging_participant_is_pinned_to_the_cpus_the_ring_does_not_use(tmp_path):
    mine = sorted(os.sched_getaffinity(0))
    p = plan(tmp_path, extra=(RECORDER,), cpus=(mine[0],))
    node = ProcessSpec('sonar', ('true',))
    assert cpus_for(node, p) == (mine[0],)
    assert cpus_for(RECORDER, p) == (tuple(mine[1:]) or (mine[0],))
    assert cpus_for(RECORDER, plan(tmp_path, extra=(RECORDER,))) is None  # no pinning asked


def recorder_specs(args: argparse.Namespace, run_dir: Path) -> list[ProcessSpec]:
    from remus_mission.cli.run import recorder_processes, scenario_from_args
    return recorder_processes(args, run_dir, scenario_from_args(args))


def dynamics_params(p: RunPlan) -> dict:
    node_specs(p)
    return yaml.safe_load((p.run_dir / 'dynamics.params.yaml').read_text())['/**']['ros__parameters']


def test_clock_period_defaults_per_mode_and_an_explicit_one_is_passed_on(tmp_path):
    assert dynamics_params(plan(tmp_path))['clock_period'] == 1.0  # lockstep
    assert dynamics_params(plan(tmp_path, mode='realtime'))['clock_period'] == 0.0
    assert dynamics_params(plan(tmp_path, clock_period=0.25))['clock_period'] == 0.25


def test_the_clock_period_is_rounded_to_whole_steps_of_at_least_one():
    assert RunParams(dt=0.0625, clock_period=1.0).clock_interval == 1.0
    assert RunParams(dt=0.0625, clock_period=0.1).clock_interval == 0.125
    assert RunParams(dt=0.0625, clock_period=0.0).clock_interval == 0.0625
    assert RunParams(dt=0.0625, clock_period=0.01).clock_interval == 0.0625
    with pytest.raises(ValueError, match='clock_period must be >= 0 s'):
        RunParams(clock_period=-1.0)


def test_the_recorder_of_a_run_awaits_the_clock_at_the_dynamics_interval(tmp_path):
    from remus_mission.cli import run as run_cli
    parser = argparse.ArgumentParser()
    run_cli.add_arguments(parser)
    for argv, interval in (([], 1.0), (['--clock-period', '0.1'], 0.125),
                           (['--mode', 'realtime'], 0.0625)):
        args = parser.parse_args(['appendix_a', *argv])
        recorder_specs(args, tmp_path)
        params = yaml.safe_load((tmp_path / 'recorder.params.yaml').read_text())
        assert params['/**']['ros__parameters']['lockstep.clock_interval'] == interval, argv


@pytest.mark.parametrize('fields, says', [
    (dict(participants=('mission',), lagging=('recorder',)), "['recorder'], which are not in"),
    (dict(participants=('recorder',), lagging=('recorder',), lag=65), 'lockstep.lag must be 0..64'),
])
def test_bad_lockstep_settings_are_named(fields, says):
    with pytest.raises(ValueError, match=says.replace('[', r'\[').replace(']', r'\]')):
        LockstepParams(**fields)


def test_stop_first_processes_are_stopped_and_reaped_before_the_others(tmp_path):
    # each child notes when SIGINT reached it; the "recorder" takes 0.5 s to drain
    script = ('import signal, sys, time\n'
              'def bye(*_):\n'
              '    open(sys.argv[1], "a").write(f"{sys.argv[2]} {time.monotonic()}\\n")\n'
              '    time.sleep(float(sys.argv[3])); sys.exit(0)\n'
              'signal.signal(signal.SIGINT, bye)\n'
              'while True: time.sleep(0.05)\n')
    log = tmp_path / 'order.txt'
    specs = [ProcessSpec('node', (sys.executable, '-c', script, str(log), 'node', '0')),
             ProcessSpec('recorder', (sys.executable, '-c', script, str(log), 'recorder', '0.5'),
                         stop_first=True)]
    children = [start(s, dict(os.environ), tmp_path) for s in specs]
    time.sleep(0.5)
    stop_all(children)
    lines = [line.split() for line in log.read_text().splitlines()]
    assert [name for name, _ in lines] == ['recorder', 'node']
    assert float(lines[1][1]) - float(lines[0][1]) >= 0.45  # the node was signalled after the drain
    assert all(ch.popen.returncode == 0 for ch in children)


def test_the_recorder_of_a_run_waits_for_the_autopilots_topics_as_long_as_the_start_may_take(tmp_path):
    from remus_mission.cli import run as run_cli
    from remus_mission.launch.node_params import startup_timeout
    parser = argparse.ArgumentParser()
    run_cli.add_arguments(parser)
    for argv, join in (([], startup_timeout(10.0) / 2.0), (['--no-autopilot'], 3.0)):
        recorder_specs(parser.parse_args(['appendix_a', *argv]), tmp_path)
        params = yaml.safe_load((tmp_path / 'recorder.params.yaml').read_text())
        assert params['/**']['ros__parameters']['lockstep.join_timeout'] == join, argv


def test_a_child_that_ignores_sigint_and_sigterm_leaves_its_stack_in_its_log_and_is_killed(tmp_path):
    script = ('import signal, time\n'
              'from remus_msgs_py.process import enable_stack_dumps\n'
              'enable_stack_dumps()\n'
              'signal.signal(signal.SIGINT, signal.SIG_IGN)\n'
              'signal.signal(signal.SIGTERM, signal.SIG_IGN)\n'
              'def stuck_in_shutdown():\n'
              '    while True: time.sleep(0.05)\n'
              'print("ready", flush=True)\n'
              'stuck_in_shutdown()\n')
    polite = ProcessSpec('polite', (sys.executable, '-c', 'import time; time.sleep(60)'))
    children = [start(ProcessSpec('stuck', (sys.executable, '-c', script)), dict(os.environ), tmp_path),
                start(polite, dict(os.environ), tmp_path)]
    end = time.monotonic() + 10
    while 'ready' not in (tmp_path / 'stuck.log').read_text() and time.monotonic() < end:
        time.sleep(0.05)
    stop_all(children, int_deadline=0.3, term_deadline=0.3)
    stuck, polite_child = children
    assert stuck.hung and stuck.popen.returncode == -9
    assert 'in stuck_in_shutdown' in (tmp_path / 'stuck.log').read_text()
    assert not polite_child.hung and polite_child.popen.returncode == -2  # SIGINT sufficed
    from remus_mission.launch.orchestrate import stop_failure
    assert 'did not stop on SIGINT or SIGTERM' in stop_failure(stuck)


STUBBORN = ('import json, signal, sys, time\n'
            'from remus_msgs_py.process import enable_stack_dumps\n'
            'enable_stack_dumps()\n'
            'signal.signal(signal.SIGINT, signal.SIG_IGN)\n'
            'signal.signal(signal.SIGTERM, signal.SIG_IGN)\n'
            'open(sys.argv[1], "w").write(json.dumps({"completed": True}))  # the mission "ends"\n'
            'while True: time.sleep(0.05)\n')


@pytest.mark.parametrize('stop_first', [False, True])
def test_a_process_that_hangs_after_a_completed_mission_warns_unless_it_is_stopped_first(tmp_path, stop_first):
    from remus_mission.launch.orchestrate import execute
    spec = ProcessSpec('stubborn', (sys.executable, '-c', STUBBORN, str(tmp_path / 'mission.json')),
                       required=False, stop_first=stop_first)
    result = execute(plan(tmp_path, nodes=(), extra=(spec,), stop_deadlines=(1.0, 0.5)))
    assert result.outcome == {'completed': True} and result.exit_codes == {'stubborn': -9}
    assert 'File "<string>", line 7' in (tmp_path / 'stubborn.log').read_text()  # where it hung
    if stop_first:  # a recorder that hangs may not have closed its bag: the run fails
        assert not result.ok and result.failed == 'stubborn' and not result.warnings
    else:
        assert result.ok and result.failed is None
        assert result.warnings == ('stubborn did not stop on SIGINT or SIGTERM (exit code -9; a remus-sim '
                                   "process writes its threads' stacks at the end of stubborn.log)",)


def test_no_record_plans_no_recorder_so_the_dynamics_waits_for_the_mission_alone(tmp_path):
    from remus_mission.cli import run as run_cli
    parser = argparse.ArgumentParser()
    run_cli.add_arguments(parser)
    for name in 'ab':
        (tmp_path / name).mkdir()
    recorded = recorder_specs(parser.parse_args(['appendix_a']), tmp_path / 'a')
    assert [s.participant for s in recorded] == ['recorder']  # by default a run records
    extra = tuple(recorder_specs(parser.parse_args(['appendix_a', '--no-record']), tmp_path / 'b'))
    assert extra == () and not (tmp_path / 'b' / 'recorder.params.yaml').exists()
    p = plan(tmp_path / 'b', extra=extra)
    assert participants(p) == ['mission'] and lagging(p) == ([], 0)
    params = dynamics_params(p)
    assert params['lockstep.participants'] == ['mission'] and params['lockstep.lag'] == 0


def test_the_runs_recorder_awaits_the_missions_start_up_topics_unless_the_run_has_no_mission(tmp_path):
    from remus_mission.cli import run as run_cli
    from remus_msgs_py import contract as c
    parser = argparse.ArgumentParser()
    run_cli.add_arguments(parser)
    at_start = {}
    for name, extra in (('with', []), ('without', ['--no-mission'])):
        (tmp_path / name).mkdir()
        recorder_specs(parser.parse_args(['appendix_a', *extra]), tmp_path / name)
        doc = yaml.safe_load((tmp_path / name / 'recorder.params.yaml').read_text())
        at_start[name] = doc['/**']['ros__parameters'].get('lockstep.at_start', [])  # an empty list is left out
    assert sorted(at_start['with']) == sorted([c.PATH.name, c.OBSTACLES.name, c.STATUS.name])
    assert at_start['without'] == []

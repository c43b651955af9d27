"""``ros2 launch remus_mission sim.launch.py`` starts what ``remus-sim run`` starts.

For several option sets, the launch module's entries are held to the plan ``remus-sim run``
itself builds for the same options (its ``main`` is run with the launcher's ``execute`` replaced
by one that only writes the params files and keeps the specs): the same executables, the same
``--ros-args`` (params files, ``-p`` and ``-r``) in the same order, the same lockstep
participants and environment policy, and byte-identical params files. The launch file itself is
read with :mod:`ast` (no ROS import at module level, only names the launch module exports); where
``launch_ros`` is importable its description is built for real. The entries are also started as
processes, as a launch would, until the watcher writes the run's summary.
"""
from __future__ import annotations

import argparse
import ast
import dataclasses
import importlib.util
import json
import os
import re
import subprocess
import sys
import time
from pathlib import Path

import pytest

from remus_mission.launch import launch_description as ld
from remus_mission.launch import orchestrate
from remus_mission.launch.node_params import NODE_NAMES
from remus_mission.launch.procs import ProcessSpec, child_env, start, stop_all

ROOT = Path(__file__).resolve().parents[2]
LAUNCH_FILE = ROOT / 'remus_mission' / 'launch' / 'sim.launch.py'
PACKAGES = ('remus_msgs_py', 'remus_dynamics', 'remus_sonar', 'remus_autopilot', 'remus_mission')

CASES = {
    'defaults: appendix_a, lockstep, recorded': ({}, []),
    'realtime, not recorded, rate and timeout': (
        {'scenario': 'single_point_on_path', 'mode': 'realtime', 'record': 'false', 'rate': '5',
         'timeout': '4'},
        ['single_point_on_path', '--mode', 'realtime', '--no-record', '--rate', '5', '--timeout', '4']),
    'own autopilot, a clock period, thesis mode': (
        {'scenario': 'figure_eight', 'autopilot': 'false', 'clock_period': '0.25',
         'scenario_mode': 'thesis'},
        ['figure_eight', '--no-autopilot', '--clock-period', '0.25', '--scenario-mode', 'thesis']),
    'no mission node, no sonar, realtime recorded': (
        {'mission': 'false', 'sonar': 'false', 'mode': 'realtime'},
        ['--no-mission', '--no-sonar', '--mode', 'realtime']),
    'a 3-D scenario': ({'scenario': 'depth_change'}, ['depth_change']),
}


def what_run_starts(argv: list[str], run_dir: Path, monkeypatch) -> tuple[orchestrate.RunPlan, list[ProcessSpec]]:
    """The plan and the specs, in start order, of ``remus-sim run ARGV --run-dir RUN_DIR``: its own
    ``main``, with ``execute`` stopped short of starting anything."""
    from remus_mission.cli import run as run_cli
    seen: list[tuple[orchestrate.RunPlan, list[ProcessSpec]]] = []

    def fake_execute(plan, **_):
        specs = orchestrate.node_specs(plan)
        seen.append((plan, [*[s for s in specs if s.name != 'dynamics'], *plan.extra,  # execute's order
                            *[s for s in specs if s.name == 'dynamics']]))
        return orchestrate.RunResult(False, None, None, 'not run', {}, 0.0, interrupted=True)

    monkeypatch.setattr(orchestrate, 'execute', fake_execute)
    parser = argparse.ArgumentParser()
    run_cli.add_arguments(parser)
    args = parser.parse_args([*argv, '--run-dir', str(run_dir), '--no-pin', '--json'])
    assert run_cli.main(args) == 130
    (got,) = seen
    return got


def launch_of(values: dict[str, str], run_dir: Path) -> ld.LaunchPlan:
    plan, lock = ld.prepare(ld.inputs_from_arguments({**values, 'run_dir': str(run_dir)}))
    lock.release()
    return plan


@pytest.mark.parametrize('case', list(CASES))
def test_the_launch_entries_are_what_remus_sim_run_starts(case, tmp_path, monkeypatch, capsys):
    values, argv = CASES[case]
    ours, theirs = tmp_path / 'launch', tmp_path / 'run'
    plan = launch_of(values, ours)
    run_plan, specs = what_run_starts(argv, theirs, monkeypatch)

    def rel(text: str, run_dir: Path) -> str:
        return text.replace(str(run_dir.resolve()), '<run>').replace(str(run_dir), '<run>')

    assert [e.name for e in plan.entries] == [s.name for s in specs]
    assert plan.participants == tuple(orchestrate.participants(run_plan))
    assert plan.mode == run_plan.mode and plan.scenario.name == run_plan.scenario.name
    for entry, spec in zip(plan.entries, specs):
        assert entry.executable == Path(spec.argv[0]).name and spec.argv[1] == '--ros-args', spec.name
        assert entry.package == ld.PACKAGE_OF[entry.executable]
        assert [rel(a, ours) for a in entry.ros_arguments] == [rel(a, theirs) for a in spec.argv[2:]], spec.name
        assert entry.participant == (spec.participant or (spec.name if spec.name in plan.participants else None))
        assert (entry.required, entry.stop_first, dict(entry.env)) == (spec.required, spec.stop_first, dict(spec.env))
        for mine, run_file in zip(entry.params_files, _params_files(spec), strict=True):
            assert rel(Path(mine).read_text(), ours) == rel(Path(run_file).read_text(), theirs), mine
    assert rel((ours / 'scenario.yaml').read_text(), ours) == rel((theirs / 'scenario.yaml').read_text(), theirs)
    policy = child_env(plan.domain_id, {})
    assert {k: plan.env[k] for k in policy} == policy
    assert 'ROS_LOCALHOST_ONLY' not in plan.env
    assert plan.bag == (ours / 'run.mcap' if values.get('record', 'true') == 'true' else None)


def _params_files(spec: ProcessSpec) -> list[str]:
    return [b for a, b in zip(spec.argv, spec.argv[1:]) if a == '--params-file']


def test_remaps_and_parameters_reach_their_node_and_the_recorder_takes_the_autopilots_remaps(tmp_path):
    from remus_mission.launch.node_params import node_args
    from remus_mission.scenario import find_scenario, load_scenario
    rules = node_args(['autopilot:/remus/sonar/points:=/driver/points'], ['autopilot:contacts_input:=scan'])
    plan = ld.launch_plan(load_scenario(find_scenario('appendix_a')), tmp_path, domain_id=7, node_args=rules,
                          nodes=('dynamics', 'autopilot', 'mission'), base_env={})
    autopilot = plan.entry('autopilot')
    assert autopilot.remaps == (('/remus/sonar/points', '/driver/points'),)
    assert autopilot.parameters == (('contacts_input', 'scan'),)
    assert autopilot.params_files == (str(tmp_path / 'autopilot.params.yaml'),)
    assert autopilot.ros_arguments.index('--params-file') < autopilot.ros_arguments.index('-p')  # -p wins
    assert plan.entry('recorder').remaps == (('/remus/sonar/points', '/driver/points'),)
    assert 'sonar' not in [e.name for e in plan.entries]
    assert plan.env == child_env(7, {})


@pytest.mark.parametrize('values, message', [
    ({'mode': 'fast'}, 'mode:=fast: expected lockstep or realtime'),
    ({'record': 'yes'}, 'record:=yes: expected true or false'),
    ({'autopilot': 'off'}, 'autopilot:=off: expected true or false'),
    ({'rate': '0'}, 'rate:=0: must be > 0'),
    ({'timeout': 'soon'}, 'timeout:=soon: expected a number'),
    ({'clock_period': '-1'}, 'clock_period:=-1: must be >= 0'),
    ({'domain_id': '300'}, 'domain_id:=300: expected an integer in 0..232'),
    ({'scenario_mode': 'exact'}, 'scenario_mode:=exact: expected thesis or corrected'),
    ({'senario': 'x'}, "unknown launch argument 'senario'"),
])
def test_a_bad_launch_argument_is_refused_naming_it(values, message):
    with pytest.raises(ld.LaunchArgumentError, match=re.escape(message)):
        ld.inputs_from_arguments(values)


def test_the_defaults_are_remus_sim_runs():
    assert ld.inputs_from_arguments({}) == ld.LaunchInputs()
    got = ld.inputs_from_arguments({a.name: a.default for a in ld.ARGUMENTS})
    assert got == ld.LaunchInputs(scenario='appendix_a', mode='lockstep', rate=1.0, timeout=10.0,
                                  record=True, nodes=NODE_NAMES)


def test_every_launch_argument_mirrors_an_option_of_remus_sim_run():
    from remus_mission.cli import run as run_cli
    parser = argparse.ArgumentParser()
    run_cli.add_arguments(parser)
    options = {o for a in parser._actions for o in a.option_strings} | {'scenario'}
    mirrored = {'scenario': 'scenario', 'record': '--no-record',
                **{n: f'--no-{n}' for n in NODE_NAMES}}
    for arg in ld.ARGUMENTS:
        option = mirrored.get(arg.name, '--' + arg.name.replace('_', '-'))
        assert option in options, arg.name
        assert f'run {option if option != "scenario" else "SCENARIO"}' in arg.description, arg.name
    defaults = vars(parser.parse_args([]))
    assert float(next(a.default for a in ld.ARGUMENTS if a.name == 'rate')) == defaults['rate']
    assert float(next(a.default for a in ld.ARGUMENTS if a.name == 'timeout')) == defaults['timeout']


def test_the_package_of_each_executable_is_the_one_whose_setup_py_declares_it():
    declared = {}
    for pkg in PACKAGES:
        tree = ast.parse((ROOT / pkg / 'setup.py').read_text())
        for node in ast.walk(tree):
            if isinstance(node, ast.Constant) and isinstance(node.value, str) and ' = ' in node.value \
                    and ':' in node.value:
                declared[node.value.split(' = ')[0].strip()] = pkg
    assert ld.PACKAGE_OF == declared


def test_a_process_that_is_no_suite_node_has_no_entry():
    with pytest.raises(ValueError, match='is no remus-sim node'):
        ld.entry_of(ProcessSpec('mine', ('/usr/bin/my-driver', '--ros-args')))
    with pytest.raises(ValueError, match='is no remus-sim node'):
        ld.entry_of(ProcessSpec('dynamics', ('/x/remus-dynamics', '--help')))


def test_the_setup_py_installs_the_launch_file_into_share():
    text = (ROOT / 'remus_mission' / 'setup.py').read_text()
    assert "('share/' + package_name + '/launch', ['launch/sim.launch.py'])" in text


# -- the launch file -----------------------------------------------------------------------------

def launch_file_tree() -> ast.Module:
    return ast.parse(LAUNCH_FILE.read_text(encoding='utf-8'), filename=str(LAUNCH_FILE))


def test_the_launch_file_imports_nothing_of_ros_at_module_level():
    tree = launch_file_tree()
    top = [n for n in tree.body if isinstance(n, (ast.Import, ast.ImportFrom))]
    assert [ast.unparse(n) for n in top] == ['from __future__ import annotations']
    names = {n.name for n in tree.body if isinstance(n, ast.FunctionDef)}
    assert {'generate_launch_description', 'launch_setup'} <= names


def test_the_launch_file_names_only_what_the_launch_module_exports():
    tree = launch_file_tree()
    imported = {a.name for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)
                and n.module == 'remus_mission.launch.launch_description' for a in n.names}
    assert imported and imported <= set(ld.__all__)
    modules = {n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)}
    ours = {m for m in modules if m and m.startswith('remus')}
    assert ours == {'remus_mission.launch.launch_description'}  # the node table comes from there only
    fields = {f.name for f in dataclasses.fields(ld.LaunchEntry)}
    used = {n.attr for n in ast.walk(tree) if isinstance(n, ast.Attribute)
            and isinstance(n.value, ast.Name) and n.value.id == 'e'}
    assert used and used <= fields
    plan_used = {n.attr for n in ast.walk(tree) if isinstance(n, ast.Attribute)
                 and isinstance(n.value, ast.Name) and n.value.id == 'plan'}
    assert plan_used <= {f.name for f in dataclasses.fields(ld.LaunchPlan)} | {'watcher_argv', 'entry'}
    docstrings = {id(n.value) for n in ast.walk(tree) if isinstance(n, ast.Expr)}  # and attribute docs
    strings = [n.value for n in ast.walk(tree) if isinstance(n, ast.Constant) and isinstance(n.value, str)
               and id(n) not in docstrings]
    assert not [t for t in strings if 'remus-' in t or '.params.yaml' in t]  # no node table of its own
    names = {n.id for n in ast.walk(tree) if isinstance(n, ast.Name)}
    assert not names & {'node_specs', 'recorder_process', 'RunPlan', 'NODE_NAMES'}


@pytest.mark.skipif(importlib.util.find_spec('launch_ros') is None,
                    reason='launch_ros is not installed (no ROS 2 launch in the PyPI wheels)')
def test_the_launch_description_builds_its_nodes_from_the_entries(tmp_path):  # pragma: no cover
    from launch import LaunchContext
    from launch.actions import DeclareLaunchArgument, OpaqueFunction, RegisterEventHandler
    from launch.event_handlers import OnShutdown
    from launch.events import Shutdown as ShutdownEvent
    from launch_ros.actions import Node
    spec = importlib.util.spec_from_file_location('sim_launch', LAUNCH_FILE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    description = module.generate_launch_description()
    declared = [e.name for e in description.entities if isinstance(e, DeclareLaunchArgument)]
    assert declared == [a.name for a in ld.ARGUMENTS]
    assert any(isinstance(e, OpaqueFunction) for e in description.entities)
    context = LaunchContext()
    context.launch_configurations.update({a.name: a.default for a in ld.ARGUMENTS})
    context.launch_configurations.update({'run_dir': str(tmp_path / 'run'), 'scenario': 'single_point_on_path'})
    actions = module.launch_setup(context)
    try:
        nodes = [a for a in actions if isinstance(a, Node)]
        assert [(n.node_package, n.node_executable) for n in nodes] == [
            ('remus_mission', 'remus-mission'), ('remus_autopilot', 'remus-autopilot'),
            ('remus_sonar', 'remus-sonar'), ('remus_mission', 'remus-recorder'),
            ('remus_dynamics', 'remus-dynamics')]
        assert (tmp_path / 'run' / 'recorder.params.yaml').is_file()
    finally:
        for a in actions:
            if isinstance(a, RegisterEventHandler) and isinstance(a.event_handler, OnShutdown):
                a.event_handler.handle(ShutdownEvent(), context)  # frees the domain id


# -- the entries run a mission -------------------------------------------------------------------

def test_the_entries_started_as_processes_complete_the_mission_and_the_watcher_writes_the_summary(tmp_path):
    """What the launch does, without launch: each entry as ``<script> --ros-args ...`` with the
    plan's environment, the watcher beside them; the summary is ``remus-sim local``'s."""
    bin_dir = Path(sys.executable).parent
    plan, lock = ld.prepare(ld.inputs_from_arguments({'scenario': 'single_point_on_path',
                                                      'run_dir': str(tmp_path / 'run')}))
    children = []
    try:
        watcher = start(ProcessSpec('watcher', plan.watcher_argv()), plan.env, plan.run_dir)
        children.append(watcher)
        for e in plan.entries:
            children.append(start(ProcessSpec(e.name, (str(bin_dir / e.executable), '--ros-args',
                                                       *e.ros_arguments), e.env), plan.env, plan.run_dir))
        end = time.monotonic() + 180
        while watcher.returncode() is None:
            dead = [ch.name for ch in children[1:] if ch.returncode() is not None]
            assert not dead, f'{dead} exited before the mission ended'
            assert time.monotonic() < end, 'no summary within 180 s'
            time.sleep(0.1)
        recorder = [ch for ch in children if ch.name == 'recorder']
        stop_all(recorder)  # first, as the launch does
        stop_all(children)
    finally:
        stop_all(children, int_deadline=2.0, term_deadline=2.0)
        lock.release()
    assert watcher.returncode() == 0, (plan.run_dir / 'watcher.log').read_text()
    assert [ch.returncode() for ch in children] == [0] * len(children), \
        {ch.name: ch.returncode() for ch in children}
    summary = json.loads((plan.run_dir / 'summary.json').read_text())
    local = subprocess.run([str(bin_dir / 'remus-sim'), 'local', 'single_point_on_path', '--json'],
                           capture_output=True, text=True, env={**os.environ}, check=True)
    expected = json.loads(local.stdout)
    assert {k: v for k, v in summary.items() if k != 'run'} == expected
    assert summary['run']['launcher'].startswith('ros2 launch') and summary['run']['domain_id'] == plan.domain_id
    assert json.loads((plan.run_dir / 'mission.json').read_text())['completed'] is True
    assert (plan.run_dir / 'run.mcap').stat().st_size > 0

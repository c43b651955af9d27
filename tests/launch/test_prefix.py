"""``remus-sim run --prefix NODE:CMD`` and ``--discovery-range``: the option's parsing, the plan's
commands (a prefixed process is ``CMD <its argv>``, exec'd, never forked), the children's
environment, one-line usage errors, and one short run with a prefixed node."""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from remus_mission.cli import main as cli_main
from remus_mission.launch.orchestrate import (PREFIXABLE, RunPlan, forked_mains, launch_specs,
                                              parse_prefixes)
from remus_mission.launch.procs import ProcessSpec, child_env
from remus_mission.scenario import find_scenario, load_scenario

STARTED = ('dynamics', 'sonar', 'autopilot', 'mission', 'recorder')
SHORT = Path(__file__).parents[1] / 'ros' / 'data' / 'short_obstacle.yaml'


def test_a_prefix_is_split_as_a_shell_would_and_kept_by_process_name():
    got = parse_prefixes(["sonar:ip netns exec 'host b'", 'recorder:nice -n 5'], STARTED)
    assert got == {'sonar': ('ip', 'netns', 'exec', 'host b'), 'recorder': ('nice', '-n', '5')}
    assert parse_prefixes([], STARTED) == {}
    assert set(PREFIXABLE) == {'dynamics', 'sonar', 'autopilot', 'mission', 'recorder', 'foxglove'}


@pytest.mark.parametrize('item, match', [
    ('planner:nice', 'expected NODE:CMD with NODE one of dynamics'),
    ('sonar', 'expected NODE:CMD'),
    ('sonar:', 'empty command'),
    ('sonar:   ', 'empty command'),
    ("sonar:ip netns exec 'b", 'No closing quotation'),
    ('sonar:no-such-command-here -x', "command 'no-such-command-here' not found"),
    ('foxglove:nice', 'this run does not start the foxglove'),
])
def test_a_bad_prefix_is_refused_naming_the_item(item, match):
    with pytest.raises(ValueError, match=match):
        parse_prefixes([item], STARTED)


def test_a_second_prefix_for_one_process_is_refused():
    with pytest.raises(ValueError, match='a second prefix for the sonar'):
        parse_prefixes(['sonar:nice', 'sonar:env'], STARTED)


def test_a_prefixed_process_is_its_prefix_then_its_usual_command_and_is_never_forked(tmp_path):
    recorder = ProcessSpec('recorder', ('/bin/true', '--ros-args'), participant='recorder', lag=32)
    plain = RunPlan(load_scenario(find_scenario('appendix_a')), tmp_path, 5, extra=(recorder,))
    prefix = {'sonar': ('ip', 'netns', 'exec', 'b'), 'recorder': ('nice',)}
    prefixed = RunPlan(load_scenario(find_scenario('appendix_a')), tmp_path, 5, extra=(recorder,),
                       prefix=prefix)
    before, after = launch_specs(plain), launch_specs(prefixed)
    assert [s.name for s in after] == ['mission', 'autopilot', 'sonar', 'recorder', 'dynamics']
    for old, new in zip(before, after):
        assert new.argv == (*prefix.get(old.name, ()), *old.argv)
        assert (new.participant, new.lag) == (old.participant, old.lag)
    assert after[2].argv[4].endswith('remus-sonar')  # ip netns exec b <the console script> ...
    assert set(forked_mains(after, exclude=prefix)) == {'mission', 'autopilot', 'dynamics'}
    assert set(forked_mains(before)) == {'mission', 'autopilot', 'sonar', 'dynamics'}


def test_the_children_get_the_discovery_range_asked_for_and_the_users_dds_settings():
    base = {'ROS_LOCALHOST_ONLY': '1', 'ROS_STATIC_PEERS': '192.0.2.2',
            'FASTDDS_BUILTIN_TRANSPORTS': 'UDPv4', 'ROS_AUTOMATIC_DISCOVERY_RANGE': 'SUBNET'}
    local = child_env(7, base)
    assert local['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'LOCALHOST' and local['ROS_DOMAIN_ID'] == '7'
    assert 'ROS_LOCALHOST_ONLY' not in local
    subnet = child_env(7, base, discovery_range='SUBNET')
    assert subnet['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'SUBNET'
    assert subnet['ROS_STATIC_PEERS'] == '192.0.2.2' and subnet['FASTDDS_BUILTIN_TRANSPORTS'] == 'UDPv4'


@pytest.mark.parametrize('args, match', [
    (['--prefix', 'planner:nice'], "--prefix 'planner:nice': expected NODE:CMD"),
    (['--prefix', 'sonar:'], "--prefix 'sonar:': empty command"),
    (['--no-sonar', '--prefix', 'sonar:nice'], 'this run does not start the sonar'),
    (['--no-record', '--prefix', 'recorder:nice'], 'this run does not start the recorder'),
])
def test_run_refuses_a_bad_prefix_with_one_line_and_exit_2_before_making_the_run_folder(
        tmp_path, capsys, args, match):
    assert cli_main(['run', str(SHORT), '--run-dir', str(tmp_path / 'run'), *args]) == 2
    err = capsys.readouterr().err
    assert err.startswith('remus-sim run: error: ') and match in err and err.count('\n') == 1, err
    assert not (tmp_path / 'run').exists()


def test_a_run_with_a_prefixed_node_execs_it_under_the_prefix_and_ends_cleanly(tmp_path):
    env = {k: v for k, v in os.environ.items() if k != 'ROS_DOMAIN_ID'}
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    sim = str(Path(sys.executable).parent / 'remus-sim')
    proc = subprocess.run([sim, 'run', str(SHORT), '--json', '--run-dir', str(tmp_path / 'run'), '--no-record',
                           '--prefix', 'sonar:env REMUS_PREFIXED=1'],
                          capture_output=True, text=True, env=env, timeout=120)
    assert proc.returncode == 0, proc.stderr
    run = json.loads((tmp_path / 'run' / 'summary.json').read_text())['run']
    assert run['exit_codes'] == {'mission': 0, 'autopilot': 0, 'sonar': 0, 'dynamics': 0}
    assert run['prefix'] == {'sonar': 'env REMUS_PREFIXED=1'} and run['discovery_range'] == 'localhost'
    started = [line for line in (tmp_path / 'run' / 'launcher.log').read_text().splitlines()
               if ']: started ' in line]
    sonar = [line for line in started if 'started sonar (pid ' in line]
    assert len(sonar) == 1 and ', forked)' not in sonar[0] and '): env REMUS_PREFIXED=1 /' in sonar[0], started
    assert sum(', forked)' in line for line in started) == 3

"""The five packages build with colcon as ament_python packages, as in a ROS 2 workspace, and
what the install holds runs: every console script the setup.py files declare is where ``ros2 run
<pkg> <exe>`` looks (``install/<pkg>/lib/<pkg>/``) and answers ``--help``, ``remus-sim
scenarios`` answers from the install, a node started from the install (its own copy of the
packages, not this checkout) comes up and stops cleanly, and ``sim.launch.py`` is in
``share/remus_mission/launch/`` with its node table made from the install's own packages."""
import ast
import configparser
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ('remus_msgs_py', 'remus_dynamics', 'remus_sonar', 'remus_autopilot', 'remus_mission')


def declared_console_scripts(pkg: str) -> set[str]:
    """The console scripts ``<pkg>/setup.py`` declares (its ``entry_points['console_scripts']``),
    read with :mod:`ast`."""
    tree = ast.parse((ROOT / pkg / 'setup.py').read_text(encoding='utf-8'))
    out: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Dict):
            for key, value in zip(node.keys, node.values):
                if isinstance(key, ast.Constant) and key.value == 'console_scripts':
                    out |= {ast.literal_eval(v).split('=')[0].strip() for v in value.elts}
    return out


EXECUTABLES = {pkg: scripts for pkg in PACKAGES for scripts in [declared_console_scripts(pkg)] if scripts}
"""Package -> its console scripts, from the setup.py files (every one ``ros2 run`` can start)."""


@pytest.fixture(scope='module')
def install(tmp_path_factory) -> Path:
    colcon = shutil.which('colcon', path=str(Path(sys.executable).parent))
    if colcon is None:
        pytest.skip('colcon-common-extensions is not installed')
    ws = tmp_path_factory.mktemp('ws')
    for pkg in PACKAGES:  # a copy: colcon writes build/ and egg-info into the sources
        shutil.copytree(ROOT / pkg, ws / 'src' / pkg,
                        ignore=shutil.ignore_patterns('*.egg-info', '__pycache__', 'build'))
    env = {**os.environ, 'PATH': f'{Path(sys.executable).parent}:{os.environ["PATH"]}'}
    proc = subprocess.run([colcon, 'build', '--base-paths', 'src', '--event-handlers', 'console_direct-'],
                          cwd=ws, env=env, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    return ws / 'install'


def console_scripts(install: Path, pkg: str) -> set[str]:
    """The console scripts the install's metadata of ``pkg`` declares."""
    (info,) = install.glob(f'{pkg}/lib/python*/site-packages/{pkg}-*-info')
    entry_points = configparser.ConfigParser()
    entry_points.read(info / 'entry_points.txt')  # none: no console scripts
    return set(entry_points['console_scripts']) if entry_points.has_section('console_scripts') else set()


def install_env(install: Path) -> dict[str, str]:
    """The environment ``source install/setup.sh`` gives: the install's packages first."""
    site = [str(p) for pkg in PACKAGES for p in install.glob(f'{pkg}/lib/python*/site-packages')]
    env = dict(os.environ)
    env['PYTHONPATH'] = os.pathsep.join([*site, env.get('PYTHONPATH', '')]).rstrip(os.pathsep)
    env['AMENT_PREFIX_PATH'] = os.pathsep.join(str(install / pkg) for pkg in PACKAGES)
    env['PYTHONUNBUFFERED'] = '1'
    return env


def test_the_executables_are_read_from_every_setup_py():
    assert EXECUTABLES['remus_mission'] >= {'remus-sim', 'remus-mission', 'remus-recorder', 'remus-foxglove'}
    assert {p: EXECUTABLES[p] for p in ('remus_dynamics', 'remus_sonar', 'remus_autopilot')} == {
        'remus_dynamics': {'remus-dynamics'}, 'remus_sonar': {'remus-sonar', 'remus-sonar-detector'},
        'remus_autopilot': {'remus-autopilot'}}
    assert 'remus_msgs_py' not in EXECUTABLES


def test_colcon_build_installs_every_package_with_its_executables(install):
    for pkg in PACKAGES:
        assert (install / pkg / 'share' / pkg / 'package.xml').is_file()
        assert (install / pkg / 'share' / 'ament_index' / 'resource_index' / 'packages' / pkg).is_file()
    for pkg in PACKAGES:
        assert console_scripts(install, pkg) == EXECUTABLES.get(pkg, set()), pkg
        for exe in EXECUTABLES.get(pkg, ()):
            assert (install / pkg / 'lib' / pkg / exe).is_file(), f'{pkg}: ros2 run {pkg} {exe} would fail'


@pytest.mark.parametrize('pkg, exe', [(p, e) for p, es in sorted(EXECUTABLES.items()) for e in sorted(es)])
def test_every_console_script_of_the_install_answers_help(install, pkg, exe, tmp_path):
    from remus_mission.launch.domain import acquire_domain
    lock = acquire_domain()  # a command that ignores --help starts a node: on a domain of its own
    log = tmp_path / 'out.log'
    try:
        with log.open('w') as out:
            proc = subprocess.Popen([str(install / pkg / 'lib' / pkg / exe), '--help'], cwd=tmp_path,
                                    env={**install_env(install), 'ROS_DOMAIN_ID': str(lock.domain_id),
                                         'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST'},
                                    stdout=out, stderr=subprocess.STDOUT, start_new_session=True)
            end = time.monotonic() + 60
            while proc.poll() is None and ']: recording ' not in log.read_text():  # a started node
                assert time.monotonic() < end, f'{exe} --help did not end within 60 s'
                time.sleep(0.05)
    finally:
        if proc.poll() is None:
            proc.kill()
        proc.wait()
        lock.release()
    text = log.read_text()
    assert proc.returncode == 0, text
    assert text.startswith(f'usage: {exe}'), text


def test_a_node_from_the_install_runs_its_own_copy_and_stops_cleanly_on_ctrl_c(install, tmp_path):
    from remus_mission.launch.domain import acquire_domain
    env = install_env(install)
    where = subprocess.run([sys.executable, '-c', 'import remus_mission; print(remus_mission.__file__)'],
                           env=env, capture_output=True, text=True, check=True).stdout
    assert where.startswith(str(install)), where  # not this checkout's editable install
    lock = acquire_domain()
    bag = tmp_path / 'nothing.mcap'
    log = tmp_path / 'recorder.log'
    try:
        with log.open('w') as out:
            proc = subprocess.Popen([str(install / 'remus_mission' / 'lib' / 'remus_mission' / 'remus-recorder'),
                                     '--ros-args', '-p', f'output:={bag}'],
                                    env={**env, 'ROS_DOMAIN_ID': str(lock.domain_id),
                                         'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST'},
                                    stdout=out, stderr=subprocess.STDOUT, start_new_session=True)
            end = time.monotonic() + 60
            while f'to {bag}' not in log.read_text():
                assert proc.poll() is None, log.read_text()
                assert time.monotonic() < end, f'no start line within 60 s: {log.read_text()}'
                time.sleep(0.1)
            proc.send_signal(signal.SIGINT)
            assert proc.wait(timeout=30) == 0, log.read_text()
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
        lock.release()
    text = log.read_text()
    assert 'recording ' in text and f'wrote 0 messages on 0 streams to {bag} (0 known lost)' in text, text
    assert bag.is_file()


def test_remus_sim_from_the_install_lists_the_scenarios_it_ships(install, tmp_path):
    proc = subprocess.run([str(install / 'remus_mission' / 'lib' / 'remus_mission' / 'remus-sim'), 'scenarios'],
                          cwd=tmp_path, env=install_env(install), capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert 'appendix_a' in proc.stdout and 'figure_eight' in proc.stdout, proc.stdout


def test_the_launch_file_is_installed_and_its_node_table_comes_from_the_install(install, tmp_path):
    """``ros2 launch remus_mission sim.launch.py`` finds the file in share/; its node table is made
    by an interpreter with no console script beside it or on PATH (as /usr/bin/python3 under
    ``ros2 launch``), from the install's ``lib/<pkg>/`` scripts and packages."""
    launch_file = install / 'remus_mission' / 'share' / 'remus_mission' / 'launch' / 'sim.launch.py'
    assert launch_file.is_file()
    assert launch_file.read_text() == (ROOT / 'remus_mission' / 'launch' / 'sim.launch.py').read_text()
    base = Path(getattr(sys, '_base_executable', sys.executable))
    if any(base.parent.glob('remus-*')):
        pytest.skip(f'{base.parent} holds remus-sim console scripts of its own')
    venv_site = [p for p in sys.path if p.endswith('site-packages') and p.startswith(sys.prefix)]
    env = install_env(install)
    env['PYTHONPATH'] = os.pathsep.join([env['PYTHONPATH'], *venv_site])  # numpy, yaml: not ours
    env['PATH'] = '/usr/bin:/bin'
    code = ('import json, sys\n'
            'from pathlib import Path\n'
            'import remus_mission\n'
            'from remus_mission.launch.launch_description import inputs_from_arguments, prepare\n'
            'plan, lock = prepare(inputs_from_arguments({"scenario": "single_point_on_path", '
            '"run_dir": sys.argv[1]}))\n'
            'lock.release()\n'
            'print(json.dumps({"where": remus_mission.__file__, "entries": '
            '[[e.name, e.package, e.executable, list(e.params_files)] for e in plan.entries]}))\n')
    proc = subprocess.run([str(base), '-c', code, str(tmp_path / 'run')], env=env, cwd=tmp_path,
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    doc = json.loads(proc.stdout)
    assert doc['where'].startswith(str(install)), doc['where']
    assert [e[:3] for e in doc['entries']] == [
        ['mission', 'remus_mission', 'remus-mission'], ['autopilot', 'remus_autopilot', 'remus-autopilot'],
        ['sonar', 'remus_sonar', 'remus-sonar'], ['recorder', 'remus_mission', 'remus-recorder'],
        ['dynamics', 'remus_dynamics', 'remus-dynamics']]
    for name, _, exe, params in doc['entries']:
        assert params == [str(tmp_path / 'run' / f'{name}.params.yaml')] and Path(params[0]).is_file()
        assert exe in EXECUTABLES[ld_package(exe)]


def ld_package(exe: str) -> str:
    (pkg,) = [p for p, scripts in EXECUTABLES.items() if exe in scripts]
    return pkg

"""The five packages build with colcon as ament_python packages, as in a ROS 2 workspace."""
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ('remus_msgs_py', 'remus_dynamics', 'remus_sonar', 'remus_autopilot', 'remus_mission')
EXECUTABLES = {'remus_dynamics': 'remus-dynamics', 'remus_sonar': 'remus-sonar',
               'remus_autopilot': 'remus-autopilot', 'remus_mission': 'remus-sim'}


def test_colcon_build_installs_every_package_with_its_executables(tmp_path):
    colcon = shutil.which('colcon', path=str(Path(sys.executable).parent))
    if colcon is None:
        pytest.skip('colcon-common-extensions is not installed')
    for pkg in PACKAGES:  # a copy: colcon writes build/ and egg-info into the sources
        shutil.copytree(ROOT / pkg, tmp_path / 'src' / pkg,
                        ignore=shutil.ignore_patterns('*.egg-info', '__pycache__', 'build'))
    env = {**os.environ, 'PATH': f'{Path(sys.executable).parent}:{os.environ["PATH"]}'}
    proc = subprocess.run([colcon, 'build', '--base-paths', 'src', '--event-handlers', 'console_direct-'],
                          cwd=tmp_path, env=env, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    install = tmp_path / 'install'
    for pkg in PACKAGES:
        assert (install / pkg / 'share' / pkg / 'package.xml').is_file()
        assert (install / pkg / 'share' / 'ament_index' / 'resource_index' / 'packages' / pkg).is_file()
    for pkg, exe in EXECUTABLES.items():
        assert (install / pkg / 'lib' / pkg / exe).is_file(), f'{pkg}: ros2 run {pkg} {exe} would fail'

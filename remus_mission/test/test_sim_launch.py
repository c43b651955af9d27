"""launch_testing: ``sim.launch.py`` runs a short mission to its end and writes the run's files.

For a full ROS 2 install (``colcon test --packages-select remus_mission``, or ``launch_test
remus_mission/test/test_sim_launch.py`` in a sourced workspace). Without launch_testing it skips;
the repository's own ``pytest tests`` never collects it (it lives outside ``tests/``), and
``tests/launch/test_launch_description.py`` checks the same launch file's node table there.
"""
import json
import shutil
import tempfile
import time
import unittest
from pathlib import Path

import pytest

try:
    import launch_testing
    import launch_testing.actions
    import launch_testing.asserts
except ImportError:  # no ROS 2 launch here: nothing to test with
    pytest.skip('launch_testing is not installed (it comes with a full ROS 2 install)',
                allow_module_level=True)

SCENARIO = 'single_point_on_path'
"""A one-obstacle mission of 297 simulated seconds: a few seconds in lockstep."""
DEADLINE = 180.0
"""Wall-clock seconds the mission may take, start-up included, on a busy machine."""


@pytest.mark.launch_test
def generate_test_description():
    from ament_index_python.packages import get_package_share_directory
    from launch import LaunchDescription
    from launch.actions import IncludeLaunchDescription
    from launch.launch_description_sources import PythonLaunchDescriptionSource

    run_dir = Path(tempfile.mkdtemp(prefix='remus-sim-launch-test-'))
    sim = Path(get_package_share_directory('remus_mission')) / 'launch' / 'sim.launch.py'
    return LaunchDescription([
        IncludeLaunchDescription(PythonLaunchDescriptionSource(str(sim)), launch_arguments={
            'scenario': SCENARIO, 'mode': 'lockstep', 'record': 'true', 'run_dir': str(run_dir),
            'force': 'true'}.items()),
        launch_testing.actions.ReadyToTest(),
    ]), {'run_dir': run_dir}


class TestTheMissionRuns(unittest.TestCase):
    """While the launch runs: the watcher writes the summary once the mission has ended, and the
    launch then stops itself (the recorder first); the test waits for that rather than ending
    the launch itself."""

    def test_the_mission_completes_and_the_launch_stops_itself(self, proc_info, run_dir):
        summary = run_dir / 'summary.json'
        end = time.monotonic() + DEADLINE
        while not summary.exists():
            self.assertLess(time.monotonic(), end, f'no {summary} within {DEADLINE:g} s')
            time.sleep(0.2)
        doc = json.loads(summary.read_text(encoding='utf-8'))
        self.assertEqual(doc['scenario'], SCENARIO)
        self.assertTrue(doc['completed'])
        self.assertFalse(doc['collision'])
        for name in ('mission-watcher', 'recorder', 'dynamics', 'sonar', 'autopilot'):
            proc_info.assertWaitForShutdown(process=name, timeout=30)


@launch_testing.post_shutdown_test()
class TestAfterShutdown(unittest.TestCase):
    """After the launch shut itself down: every process exited cleanly, the run folder is whole."""

    def test_every_process_exited_cleanly(self, proc_info):
        launch_testing.asserts.assertExitCodes(proc_info)

    def test_the_run_folder_holds_the_mission_outcome_and_the_bag(self, run_dir):
        try:
            outcome = json.loads((run_dir / 'mission.json').read_text(encoding='utf-8'))
            self.assertTrue(outcome['completed'])
            self.assertEqual(len(outcome['reached']), 4)
            for name in ('scenario.yaml', 'trajectory.csv', 'dynamics.params.yaml', 'recorder.params.yaml'):
                self.assertTrue((run_dir / name).is_file(), name)
            self.assertGreater((run_dir / 'run.mcap').stat().st_size, 0)
        finally:
            shutil.rmtree(run_dir, ignore_errors=True)

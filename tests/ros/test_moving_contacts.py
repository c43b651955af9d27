"""Moving contacts through the nodes (issue 12, item 7): the lockstep run of crossing_contact
records the obstacle markers re-published as they move, each where the scenario's motion puts
it at that second of simulation time. (That the run equals ``remus-sim local`` to the bit is
test_equality's: crossing_contact is a built-in planar scenario.)"""
from __future__ import annotations

import numpy as np

from remus_mission.scenario import find_scenario, load_scenario
from remus_msgs_py import contract as c

from ..recording.checks import decode_with_mcap_ros2
from .conftest import assert_no_orphans, run_sim


def test_the_obstacle_markers_follow_the_moving_obstacles_once_a_second(tmp_path):
    done = run_sim(['run', 'crossing_contact', '--run-dir', str(tmp_path / 'run')],
                   timeout=300.0)
    assert done.returncode == 0, done.stderr
    assert_no_orphans(tmp_path / 'run')
    s = load_scenario(find_scenario('crossing_contact'))
    markers = [m for topic, _, _, m in decode_with_mcap_ros2(tmp_path / 'run' / 'run.mcap')
               if topic == c.OBSTACLES.name]
    first = [(p.x, p.y) for p in markers[0].markers[0].points]
    # ENU x = east, y = north: the vessel as written at t = 0, then at t = 1, 2, ... s
    np.testing.assert_array_equal(first, s.obstacles[0].points[:, ::-1])
    assert len(markers) > 150  # the mission lasts 180.7 s
    vessel, buoy = s.obstacle_specs[0].track, s.obstacle_specs[1].motion
    for k, msg in enumerate(markers[1:], start=1):
        v, b = msg.markers[0].points[0], msg.markers[1].points[0]
        np.testing.assert_allclose((v.y, v.x), vessel.position(float(k)), atol=1e-9)
        np.testing.assert_allclose((b.y, b.x), np.add(s.obstacles[1].points[0],
                                                      buoy.displacement(float(k))), atol=1e-9)

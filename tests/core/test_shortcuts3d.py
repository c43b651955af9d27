"""The 3-D runner's shortcuts (quiet zones, the shared-depth ping, the held depth law and diving
state) change no bit: each is checked against the general path it skips (issue 11)."""
import dataclasses

import numpy as np
import pytest

from remus_mission.runner3d import compile_scenario3d, run3d
from remus_sonar.fan3d import ping_3d
from remus_sonar.world import FlatSeabed, PlaneSeabed
from test_runner3d import vertical_twin  # the planar built-in made 3-D, as there


@pytest.mark.parametrize('mode', ['corrected', 'thesis'])
def test_a_twin_without_gate_or_shared_depth_shortcut_gives_the_same_bits(mode):
    sim = compile_scenario3d(vertical_twin('appendix_a', mode))
    assert sim.sonar.points_depth == 5.0  # the shortcut is taken
    general = dataclasses.replace(sim, sonar=dataclasses.replace(sim.sonar, points_depth=None))
    assert run3d(sim).data.tobytes() == run3d(general, gate=False).data.tobytes()


@pytest.mark.parametrize('seabed', [None, FlatSeabed(8.0), PlaneSeabed(7.0, 0.05, -0.02)])
def test_a_level_ping_at_the_points_depth_is_the_general_ping_to_the_bit(seabed):
    sim = compile_scenario3d(vertical_twin('appendix_a', 'corrected'))
    sonar = dataclasses.replace(sim.sonar, seabed=seabed)
    general = dataclasses.replace(sonar, points_depth=None)
    rng = np.random.default_rng(3)
    log = run3d(sim).data
    seen = 0
    for k in range(0, len(log), 11):
        n, e, psi = log[k, 1] + rng.normal() * 3, log[k, 2] + rng.normal() * 3, log[k, 3] + rng.normal()
        a = ping_3d(sonar, n, e, 5.0, psi, max_range=sim.sonar_reach)
        b = ping_3d(general, n, e, 5.0, psi, max_range=sim.sonar_reach)
        seen += len(a) > 0
        for f in ('range', 'bearing', 'elevation', 'point', 'beam'):
            x, y = getattr(a, f), getattr(b, f)
            assert x.dtype == y.dtype and x.tobytes() == y.tobytes(), f
    assert seen > 50  # the poses reach the obstacles


def test_points_at_differing_depths_take_no_shortcut():
    sim = compile_scenario3d(vertical_twin('appendix_a', 'corrected'))
    from remus_sonar.fan3d import Sonar3D
    pts = np.array([[0.0, 0.0, 5.0], [1.0, 0.0, 6.0]])
    assert Sonar3D.from_params(sim.scenario.sonar, pts, cell=5.0).points_depth is None
    assert Sonar3D.from_params(sim.scenario.sonar, pts[:1], cell=5.0).points_depth == 5.0

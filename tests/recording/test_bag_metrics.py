"""``remus-sim metrics`` on the bag a real ``remus-sim run`` recorded gives ``remus-sim local``'s
numbers for the same scenario: lockstep is bit-identical to the in-process runner.

The run is the recording tests' lockstep run (short_avoid.yaml, real node processes). The
metrics are streamed from the bag (``analysis/bagmetrics.py``); streamed in one block or many,
they equal the metrics of the whole run read into memory, for the lockstep and the realtime bag.
"""
from __future__ import annotations

import json

import pytest

from .conftest import sim
from .test_run_recording import SCENARIO, lockstep_run, realtime_run  # noqa: F401  (the fixtures, not copies)


def test_metrics_of_a_recorded_lockstep_run_are_the_local_runs_metrics(lockstep_run):  # noqa: F811
    bag = lockstep_run / 'run.mcap'
    got = sim('metrics', str(bag), '--json')
    assert got.returncode == 0, got.stderr
    local = sim('local', str(SCENARIO), '--json')
    assert local.returncode == 0, local.stderr
    doc, expected = json.loads(got.stdout), json.loads(local.stdout)
    assert doc.pop('source') == str(bag)
    assert doc == expected  # every value, to the bit (JSON floats round-trip)
    assert doc['completed'] and doc['psi_oa_episodes'] >= 1 and doc['psi_oa_max_deg'] > 1.0
    assert len(doc['waypoints']) == 1 and doc['obstacles'] == ['cluster']


@pytest.mark.parametrize('block', [2, 7, 64, 10 ** 7])
def test_streamed_metrics_of_recorded_bags_equal_the_whole_runs_in_one_block_or_many(
        lockstep_run, realtime_run, block):  # noqa: F811
    from remus_mission.analysis.bagmetrics import stream_bag_metrics
    from remus_mission.analysis.bagrun import bag_scenario
    from remus_mission.analysis.runs import load_run, run_metrics
    for bag in (lockstep_run / 'run.mcap', realtime_run / 'rt.mcap'):
        whole = load_run(bag)
        run, got = stream_bag_metrics(bag, bag_scenario(bag), block=block)
        assert len(whole['t']) > 128  # several blocks of 64, one of 10**7
        assert repr(got) == repr(run_metrics(whole)), (bag, block)  # every field, to the bit
        assert (run.reached, run.completed, run.source) == (whole.reached, whole.completed, whole.source)

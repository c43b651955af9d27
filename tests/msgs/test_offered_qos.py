"""The suite's publishers offer transient-local on every contract topic (contract.offered) while
subscribers ask for the topic's own QoS: a late recorder loses nothing and joins the lockstep
with no settle time (issue 16), and nothing changes for a volatile subscriber."""
from __future__ import annotations

import ast
from pathlib import Path

import pytest

import remus_msgs_py.contract as c

ROOT = Path(__file__).resolve().parents[2]
PACKAGES = ('remus_dynamics', 'remus_sonar', 'remus_autopilot', 'remus_mission', 'remus_msgs_py')


@pytest.mark.parametrize('topic', c.TOPICS + c.TOPICS3D, ids=lambda t: t.name)
def test_the_offer_is_the_topics_qos_made_transient_local(topic):
    offer = c.offered(topic)
    assert offer.durability == 'transient_local'
    assert (offer.reliability, offer.history, offer.depth) == (
        topic.qos.reliability, topic.qos.history, topic.qos.depth)


def _publisher_qos_calls(path: Path):
    tree = ast.parse(path.read_text(encoding='utf-8'), str(path))
    for node in ast.walk(tree):
        if (isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute)
                and node.func.attr == 'create_publisher' and len(node.args) >= 3):
            qos = node.args[2]
            if isinstance(qos, ast.Call) and isinstance(qos.func, ast.Name):
                yield node.lineno, qos.func.id


def test_no_suite_publisher_offers_the_subscribers_profile():
    """Every ``create_publisher(..., <f>(topic))`` in the packages uses ``publisher_profile``:
    one that used ``topic_profile`` would offer volatile, and the recorder would fall back to
    a volatile subscription and the settle time for its topic."""
    found, wrong = 0, []
    for pkg in PACKAGES:
        for path in (ROOT / pkg).rglob('*.py'):
            for line, name in _publisher_qos_calls(path):
                found += 1
                if name == 'topic_profile':
                    wrong.append(f'{path.relative_to(ROOT)}:{line}')
    assert found >= 15, 'the scan found too few publishers: is it still looking at the code?'
    assert not wrong, 'publishers offering the volatile subscriber profile: ' + ', '.join(wrong)

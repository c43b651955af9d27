"""NED/FRD <-> ENU/FLU conversions (REP-103/REP-105)."""
import math

import numpy as np
import pytest

from remus_msgs_py.frames import (body_frd_to_flu, enu_to_ned, enu_yaw_from_quaternion,
                                  enu_yaw_to_psi, ned_to_enu, psi_to_enu_yaw,
                                  quaternion_from_enu_yaw, wrap_angle, wrap_to_pi)


@pytest.mark.parametrize('psi_deg, yaw_deg', [(0, 90), (90, 0), (180, -90), (-90, 180), (45, 45)])
def test_heading_from_north_clockwise_becomes_yaw_from_east_counter_clockwise(psi_deg, yaw_deg):
    assert math.degrees(psi_to_enu_yaw(math.radians(psi_deg))) == pytest.approx(yaw_deg)
    assert math.degrees(enu_yaw_to_psi(math.radians(yaw_deg))) == pytest.approx(
        math.degrees(wrap_angle(math.radians(psi_deg))))


def test_positions_swap_axes_both_ways():
    assert ned_to_enu(3.0, -4.0) == (-4.0, 3.0)
    assert enu_to_ned(*ned_to_enu(3.0, -4.0)) == (3.0, -4.0)


def test_body_rates_flip_sign_for_sway_and_yaw():
    assert body_frd_to_flu(1.5, 0.2, 0.1) == (1.5, -0.2, -0.1)


@pytest.mark.parametrize('yaw', [-3.0, -1.0, 0.0, 0.5, 3.1])
def test_quaternion_round_trip(yaw):
    q = quaternion_from_enu_yaw(yaw)
    assert q.x == 0.0 and q.y == 0.0
    assert enu_yaw_from_quaternion(*q) == pytest.approx(yaw)


@pytest.mark.parametrize('angle, expected', [(3 * math.pi, math.pi), (-math.pi, math.pi),
                                             (7.0, 7.0 - 2 * math.pi), (0.25, 0.25)])
def test_wrap_to_half_open_interval(angle, expected):
    assert wrap_angle(angle) == pytest.approx(expected)
    assert wrap_to_pi(np.array([angle]))[0] == pytest.approx(expected)

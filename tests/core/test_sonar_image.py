"""The sonar image (issue 12, item 6): render a ping, detect contacts in it, its wire form.

Pure: remus_sonar.image and remus_sonar.detector without ROS (rclpy's serialiser only checks the
hand-written CDR). The image path through the nodes: tests/recording/test_sonar_image_replay.py.
"""
from __future__ import annotations

import dataclasses
import math
import struct

import numpy as np
import pytest

from remus_autopilot.autopilot import initial_state, step
from remus_mission.runner import compile_scenario, initial_vehicle_state, run
from remus_mission.scenario import find_scenario, load_scenario
from remus_sonar.detector import DetectorParams, detect
from remus_sonar.image import (ImageError, ImageGeometry, ImageParams, image_cdr, lost_image_cdr,
                               read_image, render)
from remus_sonar.sonar import NO_QUIET_ZONE, Sonar, load_sonar, ping, ping_quiet, ping_real

PARAMS = load_sonar()
GEOMETRY = ImageGeometry.from_params(PARAMS)
RETURNS = DetectorParams(clustering='returns')


def block(north: float, east: float, size: int = 10) -> np.ndarray:
    """A size x size obstacle of points 1 m apart, its corner at (north, east) [m]."""
    n, e = np.meshgrid(north + np.arange(size, dtype=float), east + np.arange(size, dtype=float))
    return np.column_stack([n.ravel(), e.ravel()])


def canonical(rng: np.ndarray, brg: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    order = np.lexsort((rng, brg))
    return rng[order], brg[order]


def image_with(cells: dict[tuple[int, int], float], dtype=np.uint8) -> np.ndarray:
    pixels = np.zeros((GEOMETRY.beams, GEOMETRY.bins), dtype=dtype)
    for (row, col), value in cells.items():
        pixels[row, col] = value
    return pixels


def test_the_default_sonar_gives_121_one_degree_beams_by_111_one_metre_bins_port_first():
    g = GEOMETRY
    assert (g.beams, g.bins, g.side) == (121, 111, 60)
    np.testing.assert_allclose(g.bearing(np.array([0, 60, 120])), np.radians([-60.0, 0.0, 60.0]), atol=1e-15)
    np.testing.assert_array_equal(g.range(np.array([0, 110])), [0.0, 110.0])
    full = ImageGeometry.from_params(dataclasses.replace(PARAMS, apply_field_of_view=False))
    assert (full.beams, full.side) == (361, 180)


@pytest.mark.parametrize('change, says', [
    ({'bearing_resolution_deg': 0.0}, 'bearing_resolution_deg > 0'),
    ({'range_resolution': 0.0}, 'range_resolution > 0'),
    ({'wrap_bearing': False}, 'wrap_bearing'),
])
def test_a_sonar_without_beams_bins_or_wrapped_bearings_has_no_image(change, says):
    with pytest.raises(ValueError, match=says):
        ImageGeometry.from_params(dataclasses.replace(PARAMS, **change))


@pytest.mark.parametrize('pose', [(0.0, 0.0, 0.0), (0.0, 0.0, 0.3), (-20.0, 8.0, -0.5), (5.0, -3.0, 1.2)])
@pytest.mark.parametrize('encoding', ['mono8', '32FC1'])
def test_rendering_a_ping_and_detecting_its_returns_gives_back_exactly_its_contacts(pose, encoding):
    points = np.vstack([block(40.0, -5.0), block(70.0, 20.0, 4), block(20.0, 3.0, 2)])
    contacts = ping(Sonar.from_params(PARAMS, points), *pose)
    assert len(contacts) > 20  # points in the fan, some of them sharing a cell
    pixels = render(GEOMETRY, contacts.range, contacts.bearing, encoding)
    assert pixels.max() > 1  # a cell counts more than one return
    rng, brg = detect(GEOMETRY, pixels, RETURNS)
    want_r, want_b = canonical(contacts.range, contacts.bearing)
    got_r, got_b = canonical(rng, brg)
    np.testing.assert_array_equal(got_r, want_r)  # exactly: the quantiser's own values
    np.testing.assert_array_equal(got_b, want_b)


def test_the_realistic_sonars_returns_come_back_too_but_for_those_pushed_off_the_image():
    params = load_sonar(overrides={'measurement': {'enabled': True, 'bearing_sigma_deg': 3.0},
                                   'clutter': {'enabled': True, 'rate': 20.0},
                                   'detection': {'enabled': True}, 'occlusion': {'enabled': True}})
    sonar = Sonar.from_params(params, np.vstack([block(30.0, -40.0, 30), block(60.0, 10.0)]))
    for i in range(20):
        contacts, _ = ping_real(sonar, NO_QUIET_ZONE, 0.0, 0.0, 0.0, 7, i)
        rows, cols = GEOMETRY.cells(contacts.range, contacts.bearing)
        inside = rows >= 0
        rng, brg = detect(GEOMETRY, render(GEOMETRY, contacts.range, contacts.bearing), RETURNS)
        for got, want in zip(canonical(rng, brg), canonical(contacts.range[inside], contacts.bearing[inside])):
            np.testing.assert_array_equal(got, want)


def test_a_cell_is_a_return_from_the_threshold_up():
    pixels = image_with({(60, 10): 99, (60, 30): 100, (60, 50): 101})
    rng, _ = detect(GEOMETRY, pixels, DetectorParams(threshold=100))
    np.testing.assert_array_equal(rng, [30.0, 50.0])
    assert detect(GEOMETRY, image_with({}), DetectorParams())[0].size == 0


def test_two_blobs_in_one_beam_are_two_contacts_each_at_its_near_face():
    pixels = image_with({(70, 10): 5, (70, 11): 9, (70, 12): 3, (70, 20): 1, (70, 21): 1})
    rng, brg = detect(GEOMETRY, pixels, DetectorParams())
    np.testing.assert_array_equal(rng, [10.0, 20.0])
    np.testing.assert_array_equal(brg, GEOMETRY.bearing(np.array([70, 70])))


def test_a_blob_across_beams_is_one_contact_at_its_nearest_bin_and_weighted_bearing():
    pixels = image_with({(50, 31): 1, (51, 30): 1, (52, 30): 3, (53, 31): 1, (53, 33): 1})
    rng, brg = detect(GEOMETRY, pixels, DetectorParams())
    np.testing.assert_array_equal(rng, [30.0, 33.0])  # (53, 33) does not touch: a second blob
    np.testing.assert_allclose(brg, GEOMETRY.bearing(np.array([(51 + 3 * 52) / 4, 53])), rtol=1e-15)


def test_a_second_blob_past_a_gap_is_its_own_contact_and_corners_join_only_with_8_connectivity():
    pixels = image_with({(50, 30): 1, (51, 31): 1, (53, 40): 1})
    r8, b8 = detect(GEOMETRY, pixels, DetectorParams(connectivity=8))
    r4, b4 = detect(GEOMETRY, pixels, DetectorParams(connectivity=4))
    np.testing.assert_array_equal(r8, [30.0, 40.0])
    np.testing.assert_array_equal(b8, GEOMETRY.bearing(np.array([50, 53])))
    np.testing.assert_array_equal(r4, [30.0, 31.0, 40.0])


def test_a_block_seen_head_on_is_one_contact_at_the_range_of_its_nearest_point():
    contacts = ping(Sonar.from_params(PARAMS, block(40.0, -5.0)), 0.0, 0.0, 0.0)
    rng, brg = detect(GEOMETRY, render(GEOMETRY, contacts.range, contacts.bearing), DetectorParams())
    assert rng.tolist() == [contacts.range.min()]
    face = contacts.bearing[contacts.range == contacts.range.min()]
    assert face.min() <= brg[0] <= face.max()


@pytest.mark.parametrize('pixels, params, says', [
    (image_with({(1, 1): np.nan}, np.float32), DetectorParams(), r'data: expected finite .* row 1, column 1'),
    (image_with({(3, 4): 1.5}, np.float32), RETURNS, r'whole counts .* row 3, column 4'),
    (np.zeros((10, 10), np.uint8), DetectorParams(), 'expected 121 x 111 pixels'),
])
def test_pixels_the_detector_cannot_use_are_refused_naming_where(pixels, params, says):
    with pytest.raises(ImageError, match=says):
        detect(GEOMETRY, pixels, params)


@pytest.mark.parametrize('change, value', [('threshold', 0.0), ('threshold', math.nan),
                                           ('clustering', 'centroid'), ('connectivity', 6)])
def test_detector_parameters_out_of_range_are_refused_naming_the_field(change, value):
    with pytest.raises(ValueError, match=change):
        DetectorParams(**{change: value})


def test_image_parameters_out_of_range_are_refused_naming_the_field():
    with pytest.raises(ValueError, match='encoding'):
        ImageParams(encoding='rgb8')
    with pytest.raises(ValueError, match='contacts must be true'):
        ImageParams(publish=False, contacts=False)


# -- the wire form ---------------------------------------------------------------------------

def test_the_image_cdr_is_what_rclpy_reads_and_rclpys_image_reads_back_exactly():
    from rclpy.serialization import deserialize_message, serialize_message
    from sensor_msgs.msg import Image
    pixels = render(GEOMETRY, np.array([10.0, 10.0, 50.0]), np.radians([0.0, 0.0, -30.0]), '32FC1')
    data = image_cdr(12_500_000_000, 'sonar', pixels, '32FC1')
    msg = deserialize_message(data, Image)
    assert (msg.header.stamp.sec, msg.header.stamp.nanosec, msg.header.frame_id) == (12, 500_000_000, 'sonar')
    assert (msg.height, msg.width, msg.encoding, msg.step, msg.is_bigendian) == (121, 111, '32FC1', 444, 0)
    np.testing.assert_array_equal(np.frombuffer(bytes(msg.data), '<f4').reshape(121, 111), pixels)
    view = read_image(serialize_message(msg), GEOMETRY)
    assert (view.ns, view.frame_id, view.encoding, view.lost) == (12_500_000_000, 'sonar', '32FC1', False)
    np.testing.assert_array_equal(view.pixels, pixels)
    assert view.pixels[60, 10] == 2.0 and view.pixels[30, 50] == 1.0  # row 30: 30 deg to port


def test_a_driver_image_with_padded_rows_and_16_bits_big_endian_is_read():
    from rclpy.serialization import serialize_message
    from sensor_msgs.msg import Image
    pixels = (np.arange(121 * 111) % 1000).astype('>u2').reshape(121, 111)
    rows = np.zeros((121, 111 * 2 + 6), np.uint8)
    rows[:, :222] = pixels.view(np.uint8).reshape(121, 222)
    msg = Image(height=121, width=111, encoding='16UC1', is_bigendian=1, step=228, data=rows.tobytes())
    np.testing.assert_array_equal(read_image(serialize_message(msg), GEOMETRY).pixels, pixels)


def test_a_lost_ping_is_an_empty_image_read_as_lost():
    view = read_image(lost_image_cdr(5, 'sonar'), GEOMETRY)
    assert view.lost and view.ns == 5


def bad(**fields) -> bytes:
    from rclpy.serialization import serialize_message
    from sensor_msgs.msg import Image
    msg = Image(height=121, width=111, encoding='mono8', step=111, data=bytes(121 * 111))
    for k, v in fields.items():
        setattr(msg, k, v)
    return serialize_message(msg)


@pytest.mark.parametrize('fields, says', [
    ({'encoding': 'rgb8'}, "encoding: expected one of mono8.*got 'rgb8'"),
    ({'height': 100, 'data': bytes(100 * 111)}, r'height: expected 121 .* got 100'),
    ({'width': 110, 'step': 110, 'data': bytes(121 * 110)}, r'width: expected 111 .* got 110'),
    ({'step': 100}, r'step: expected at least width x 1 = 111 bytes for mono8, got 100'),
    ({'data': bytes(121 * 111 - 1)}, r'data: expected step x height = 13431 bytes, got 13430'),
    ({'encoding': '32FC1'}, r'step: expected at least width x 4 = 444'),
])
def test_an_image_whose_size_does_not_match_its_fields_is_refused_naming_the_field(fields, says):
    with pytest.raises(ImageError, match=says):
        read_image(bad(**fields), GEOMETRY)


def test_truncated_bytes_are_refused():
    data = image_cdr(1, 'sonar', np.zeros((121, 111), np.uint8), 'mono8')
    with pytest.raises(ImageError, match='overrun|truncated'):
        read_image(data[:-5], GEOMETRY)
    with pytest.raises(ImageError, match='truncated'):
        read_image(data[:30], GEOMETRY)
    with pytest.raises(ImageError, match='not plain CDR'):
        read_image(b'\x01\x02', GEOMETRY)


# -- the autopilot on the detector's contacts -------------------------------------------------

def run_through_image(name: str, params: DetectorParams) -> np.ndarray:
    """The runner's loop (remus_mission.runner.run, ideal sonar, a ping every step) with each
    ping's contacts rendered and detected again before the autopilot takes them."""
    sim = compile_scenario(load_scenario(find_scenario(name)))
    geometry = ImageGeometry.from_params(sim.scenario.sonar)
    x, memory, state, quiet = initial_vehicle_state(sim.scenario), None, initial_state(), NO_QUIET_ZONE
    rows = []
    for i in range(sim.steps + 1):
        contacts, quiet = ping_quiet(sim.sonar, quiet, x.north, x.east, x.psi, sim.sonar_reach)
        rng, brg = detect(geometry, render(geometry, contacts.range, contacts.bearing), params)
        cmd, state = step(sim.autopilot, x, state, rng, brg)
        rows.append((i * sim.dt, x.north, x.east, x.psi, cmd.rudder))
        if state.complete or i == sim.steps:
            break
        x, memory = sim.step_dynamics(x, memory, cmd.rudder)
    return np.array(rows)


@pytest.mark.parametrize('name', ['appendix_a', 'multiple_single_points', 'single_point_off_path'])
def test_the_autopilot_on_the_detectors_returns_steers_as_on_the_pings_own_contacts(name):
    """Same contacts, other order (image order, not point order): the window's sum may round
    otherwise, so the runs agree to round-off, not bit for bit (docs/sonar-image.md)."""
    direct = run(compile_scenario(load_scenario(find_scenario(name))))
    image = run_through_image(name, RETURNS)
    assert image.shape[0] == direct.data.shape[0]
    for k, column in enumerate(('t', 'north', 'east', 'psi', 'rudder')):
        np.testing.assert_allclose(image[:, k], direct.column(column), rtol=0, atol=1e-9, err_msg=column)
    assert np.abs(direct.column('psi_oa')).max() > 0.05  # the avoidance acted


def test_blobs_steer_otherwise_one_contact_per_obstacle_face():
    direct = run(compile_scenario(load_scenario(find_scenario('appendix_a'))))
    blobs = run_through_image('appendix_a', DetectorParams())
    n = min(blobs.shape[0], direct.data.shape[0])
    assert np.abs(blobs[:n, 4] - direct.column('rudder')[:n]).max() > 1e-3


def reference_blobs(pixels: np.ndarray, threshold: float, connectivity: int) -> list[tuple[float, float]]:
    """Blobs by breadth-first search, one (range, row) per blob at its near face: the slow,
    obvious reading of the rule."""
    above = pixels >= threshold
    seen = np.zeros_like(above)
    steps = [(0, 1), (0, -1), (1, 0), (-1, 0)] + ([(1, 1), (1, -1), (-1, 1), (-1, -1)] if connectivity == 8 else [])
    out = []
    for r0, c0 in zip(*np.nonzero(above)):
        if seen[r0, c0]:
            continue
        todo, cells = [(r0, c0)], []
        seen[r0, c0] = True
        while todo:
            r, c = todo.pop()
            cells.append((r, c))
            for dr, dc in steps:
                rr, cc = r + dr, c + dc
                if 0 <= rr < above.shape[0] and 0 <= cc < above.shape[1] and above[rr, cc] and not seen[rr, cc]:
                    seen[rr, cc] = True
                    todo.append((rr, cc))
        near = min(c for _, c in cells)
        face = [(r, float(pixels[r, c])) for r, c in cells if c == near]
        out.append((float(near), sum(r * w for r, w in face) / sum(w for _, w in face)))
    return out


@pytest.mark.parametrize('seed', range(6))
@pytest.mark.parametrize('connectivity', [8, 4])
def test_blobs_on_random_images_are_those_a_breadth_first_search_finds(seed, connectivity):
    rng = np.random.default_rng(seed)
    pixels = np.where(rng.random((GEOMETRY.beams, GEOMETRY.bins)) < 0.08,
                      rng.integers(1, 200, (GEOMETRY.beams, GEOMETRY.bins)), 0).astype(np.uint8)
    got_r, got_b = detect(GEOMETRY, pixels, DetectorParams(threshold=20, connectivity=connectivity))
    want = sorted(reference_blobs(pixels, 20, connectivity), key=lambda v: (v[1], v[0]))
    got = sorted(zip(got_r.tolist(), (got_b / GEOMETRY.bearing_step + GEOMETRY.side).tolist()),
                 key=lambda v: (v[1], v[0]))
    assert len(got) == len(want) > 100
    np.testing.assert_allclose(np.array(got), np.array(want), rtol=0, atol=1e-9)

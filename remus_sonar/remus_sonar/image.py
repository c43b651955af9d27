"""One ping as a polar intensity image, as a real forward-looking sonar's driver publishes it.

A real FLS driver gives beams x range bins of echo intensity, not contacts; a detector
(:mod:`.detector`) then finds the contacts. This module renders the returns a ping produced
(:class:`.sonar.Contacts`, ideal or through :mod:`.realism`, already quantised to the sonar's
range bins and beams) into that image, and writes and reads it as ``sensor_msgs/msg/Image`` CDR.

Layout (``contract.IMAGE_LAYOUT``, docs/sonar-image.md): row k is the beam at the thesis bearing
(k - side) * bearing step [rad, + starboard], so row 0 is the port-most beam; column j is the
range bin at j * range step [m]. The steps are the sonar's ``bearing_resolution_deg`` and
``range_resolution`` (both must be > 0). A pixel counts the returns in its cell, so rendering
loses nothing but the returns' order: :func:`.detector.detect` in ``returns`` mode gives the
ping's contacts back exactly. A return outside the image (a noisy one pushed past the fan's
edge or the last bin) is not drawn, as a real image ends at its edges.
"""
from __future__ import annotations

import math
import struct
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from remus_msgs_py.contract import IMAGE_ENCODINGS, LOST_IMAGE_HEIGHT

from .sonar import SonarParams

__all__ = ['ImageError', 'ImageGeometry', 'ImageParams', 'ImageView', 'MAX_PIXEL', 'image_cdr',
           'lost_image_cdr', 'read_image', 'render']

FloatArray = npt.NDArray[np.float64]

_DTYPE = {'mono8': 'u1', '8UC1': 'u1', 'mono16': 'u2', '16UC1': 'u2', '32FC1': 'f4', '64FC1': 'f8'}
assert tuple(_DTYPE) == IMAGE_ENCODINGS
MAX_PIXEL = {'mono8': 255.0, '32FC1': math.inf}
"""The largest pixel remus-sonar writes per encoding (counts saturate there)."""
_LE = b'\x00\x01\x00\x00'
_NS = 1_000_000_000


class ImageError(ValueError):
    """An image the detector cannot use; the text names the field, the value and what was expected."""


@dataclass(frozen=True)
class ImageParams:
    """remus-sonar's ``image.*`` parameters: ``publish`` the image of every ping (off: the node
    publishes what it did before), ``contacts`` still publish the contacts too (off when the
    detector makes them), ``encoding`` ``mono8`` (counts saturate at 255) or ``32FC1``."""

    publish: bool = False
    contacts: bool = True
    encoding: str = 'mono8'

    def __post_init__(self) -> None:
        if self.encoding not in MAX_PIXEL:
            raise ValueError(f"encoding must be one of {', '.join(MAX_PIXEL)}, got {self.encoding!r}")
        if not self.publish and not self.contacts:
            raise ValueError('contacts must be true when publish is false (the sonar would publish nothing)')


@dataclass(frozen=True)
class ImageGeometry:
    """The image's grid: ``beams`` rows ``bearing_step`` [rad] apart, ``side`` the row dead
    ahead, ``bins`` columns ``range_step`` [m] apart from the sonar."""

    beams: int
    bins: int
    side: int
    bearing_step: float
    range_step: float

    @staticmethod
    def from_params(params: SonarParams) -> 'ImageGeometry':
        """The grid of a sonar (ValueError naming the field when it has no beams or bins)."""
        if not params.bearing_resolution_deg > 0.0 or not params.range_resolution > 0.0:
            raise ValueError('a sonar image needs bearing_resolution_deg > 0 and range_resolution > 0 '
                             f'(its beams and bins), got {params.bearing_resolution_deg} and '
                             f'{params.range_resolution}')
        if not params.wrap_bearing:
            raise ValueError('a sonar image needs wrap_bearing true (a row is a bearing in the fan; '
                             "Appendix A's unwrapped bearings are not)")
        step = math.radians(params.bearing_resolution_deg)  # as Sonar.from_params
        half = math.radians(params.field_of_view_deg) / 2.0 if params.apply_field_of_view else math.pi
        side = _index(half / step)  # the largest bearing index a ping can quantise to
        return ImageGeometry(2 * side + 1, _index(params.max_range / params.range_resolution) + 1,
                             side, step, params.range_resolution)

    def cells(self, rng: FloatArray, bearing: FloatArray
              ) -> tuple[npt.NDArray[np.intp], npt.NDArray[np.intp]]:
        """(row, column) of quantised returns ``rng`` [m], ``bearing`` [rad, + starboard]; -1
        for one outside the image."""
        row = _rounded(bearing / self.bearing_step) + self.side
        col = _rounded(rng / self.range_step)
        out = (row < 0) | (row >= self.beams) | (col < 0) | (col >= self.bins)
        row[out] = -1
        col[out] = -1
        return row, col

    def bearing(self, row: FloatArray | npt.NDArray[np.intp]) -> FloatArray:
        """Thesis bearing [rad] of (possibly fractional) rows: the quantiser's own values on rows."""
        out: FloatArray = (np.asarray(row, dtype=np.float64) - self.side) * self.bearing_step
        return out

    def range(self, col: npt.NDArray[np.intp]) -> FloatArray:
        """Range [m] of columns (bin centres)."""
        out: FloatArray = col.astype(np.float64) * self.range_step
        return out


def _index(x: float) -> int:
    """``x`` rounded half away from zero, as :func:`.sonar.quantise` rounds."""
    return int(math.trunc(x + math.copysign(0.5, x)))


def _rounded(x: FloatArray) -> npt.NDArray[np.intp]:
    return np.trunc(x + np.copysign(0.5, x)).astype(np.intp)


def render(geometry: ImageGeometry, rng: FloatArray, bearing: FloatArray,
           encoding: str = 'mono8') -> npt.NDArray:
    """The image (shape (beams, bins), uint8 or float32 by ``encoding``) of one ping's returns
    ``rng`` [m] and ``bearing`` [rad, + starboard], quantised to the grid: each pixel the number
    of returns in its cell (``mono8``: at most 255)."""
    counts = np.zeros((geometry.beams, geometry.bins), dtype=np.float32)
    if rng.shape[0]:
        row, col = geometry.cells(np.asarray(rng, dtype=np.float64), np.asarray(bearing, dtype=np.float64))
        inside = row >= 0
        np.add.at(counts, (row[inside], col[inside]), 1.0)
    if encoding == 'mono8':
        return np.minimum(counts, MAX_PIXEL['mono8']).astype(np.uint8)
    return counts


# -- sensor_msgs/msg/Image as CDR ---------------------------------------------------------------

def _pad(n: int, size: int) -> bytes:
    return bytes(-n % size)


def _string(s: str) -> bytes:
    raw = s.encode('utf-8') + b'\0'
    return struct.pack('<I', len(raw)) + raw


def image_cdr(ns: int, frame_id: str, pixels: npt.NDArray, encoding: str) -> bytes:
    """``sensor_msgs/msg/Image`` (little-endian CDR) of ``pixels`` (shape (height, width), the
    encoding's dtype), stamped ``ns``; step = width x pixel size, rows packed."""
    sec, nanosec = divmod(ns, _NS)
    body = bytearray(struct.pack('<iI', sec, nanosec) + _string(frame_id))
    height, width = pixels.shape
    data = np.ascontiguousarray(pixels, dtype='<' + _DTYPE[encoding]).tobytes()
    body += _pad(len(body), 4) + struct.pack('<II', height, width) + _string(encoding) + b'\0'
    body += _pad(len(body), 4) + struct.pack('<II', len(data) // height if height else 0, len(data))
    return _LE + bytes(body) + data


def lost_image_cdr(ns: int, frame_id: str, encoding: str = 'mono8') -> bytes:
    """The image marking the ping at ``ns`` as lost (``contract.LOST_IMAGE_HEIGHT``): 0 x 0, no data."""
    return image_cdr(ns, frame_id, np.zeros((LOST_IMAGE_HEIGHT, 0), dtype=_DTYPE[encoding]), encoding)


class ImageView(NamedTuple):
    """A read image: stamp [ns], frame, encoding and ``pixels`` (shape (height, width), a
    read-only view into the message bytes; empty for a lost ping, ``lost`` True)."""

    ns: int
    frame_id: str
    encoding: str
    pixels: npt.NDArray
    lost: bool


class _Cursor:
    """Reads one CDR message; offsets relative to the body, as the encapsulation rules say."""

    def __init__(self, data: bytes) -> None:
        if len(data) < 4 or data[0] != 0 or data[1] not in (0, 1):
            raise ImageError(f'not plain CDR (encapsulation header {bytes(data[:4]).hex()!r})')
        self.data, self.pos, self.end = data, 4, '<' if data[1] == 1 else '>'

    def take(self, fmt: str, align: int) -> tuple:
        self.pos += -(self.pos - 4) % align
        try:
            out = struct.unpack_from(self.end + fmt, self.data, self.pos)
        except struct.error:
            raise ImageError(f'truncated at byte {self.pos} of {len(self.data)}') from None
        self.pos += struct.calcsize('<' + fmt)
        return out

    def string(self, field: str) -> str:
        (n,) = self.take('I', 4)
        raw = bytes(self.data[self.pos:self.pos + n])
        if n == 0 or len(raw) != n or raw[-1] != 0:
            raise ImageError(f'{field}: bad string of length {n} at byte {self.pos}')
        self.pos += n
        try:
            return raw[:-1].decode('utf-8')
        except UnicodeDecodeError:
            raise ImageError(f'{field}: not UTF-8') from None


def read_image(data: bytes, geometry: ImageGeometry | None = None) -> ImageView:
    """Read ``sensor_msgs/msg/Image`` CDR bytes; :class:`ImageError` naming the field when the
    size does not match width, height, step and encoding, the encoding is not one channel of
    ``contract.IMAGE_ENCODINGS``, or (``geometry`` given) the image is not that grid."""
    cur = _Cursor(data)
    sec, nanosec = cur.take('iI', 4)
    frame = cur.string('header.frame_id')
    height, width = cur.take('II', 4)
    encoding = cur.string('encoding')
    (bigendian,) = cur.take('B', 1)
    step, count = cur.take('II', 4)
    ns = sec * _NS + nanosec
    if ns < 0:
        raise ImageError(f'header.stamp: expected a stamp >= 0, got {ns / 1e9!r} s')
    if height == LOST_IMAGE_HEIGHT and width == 0 and count == 0:
        return ImageView(ns, frame, encoding, np.zeros((0, 0)), True)
    if encoding not in _DTYPE:
        raise ImageError(f"encoding: expected one of {', '.join(IMAGE_ENCODINGS)}, got {encoding!r}")
    dtype = np.dtype(('>' if bigendian else '<') + _DTYPE[encoding])
    if geometry is not None and (height, width) != (geometry.beams, geometry.bins):
        name, got, want = (('height', height, geometry.beams) if height != geometry.beams
                           else ('width', width, geometry.bins))
        raise ImageError(f'{name}: expected {want} ({geometry.beams} beams x {geometry.bins} range '
                         f'bins, as the sonar parameters say), got {got}')
    if step < width * dtype.itemsize:
        raise ImageError(f'step: expected at least width x {dtype.itemsize} = {width * dtype.itemsize} '
                         f'bytes for {encoding}, got {step}')
    if count != step * height:
        raise ImageError(f'data: expected step x height = {step * height} bytes, got {count}')
    if cur.pos + count > len(data):
        raise ImageError(f'data: {count} bytes overrun the message at byte {cur.pos} of {len(data)}')
    rows = np.frombuffer(data, dtype=np.uint8, count=count, offset=cur.pos).reshape(height, step)
    pixels = rows[:, :width * dtype.itemsize].view(dtype) if height else np.zeros((0, width), dtype)
    return ImageView(ns, frame, encoding, pixels, False)

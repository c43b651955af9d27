"""Contacts from a polar sonar image: threshold, connected blobs, one contact per blob.

A real forward-looking sonar's driver gives an intensity image (beams x range bins,
``contract.IMAGE_LAYOUT``), not contacts; this is the step between it and the autopilot. A cell
is a return when its intensity reaches ``threshold``; returns that touch (``connectivity`` 8:
sides and corners, 4: sides only) over (beam, bin) form a blob, and each blob gives one contact
at its near face: the range of its nearest bin and the intensity-weighted bearing of its cells
in that bin (a single cell's own beam exactly), as the autopilot wants the near edge of an
obstacle, which a blob's centre is not.

``clustering: returns`` is the exact inverse of :func:`.image.render` instead: every cell
gives as many contacts as it counts returns, at its own range and bearing. An image rendered
from a ping's contacts then gives back exactly those contacts (in image order, port to
starboard, near to far, not in the sonar's point order), so the autopilot steers on the
detector's output as on the ping's own contacts (docs/sonar-image.md says what order changes).
Blobs do not wrap round a full-circle image's first and last rows.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
import numpy.typing as npt

from .image import ImageError, ImageGeometry

__all__ = ['DetectorParams', 'MAX_RETURNS', 'detect']

FloatArray = npt.NDArray[np.float64]

MAX_RETURNS = 65535
"""The most returns one cell may count in ``returns`` mode (a larger pixel is refused)."""
_CONNECTIVITY = (8, 4)
"""8: cells touching at a side or a corner are one blob; 4: at a side only."""


@dataclass(frozen=True)
class DetectorParams:
    """The detector's ``detector.*`` parameters: ``threshold`` in the image's units (remus-sonar's
    counts: 0.5 takes any return; a real driver's 8-bit intensity: its own), ``clustering``
    ``blobs`` or ``returns``, ``connectivity`` 8 or 4 (blobs only)."""

    threshold: float = 0.5
    clustering: Literal['blobs', 'returns'] = 'blobs'
    connectivity: int = 8

    def __post_init__(self) -> None:
        if not self.threshold > 0.0 or not math.isfinite(self.threshold):
            raise ValueError(f'threshold must be a finite number > 0, got {self.threshold}')
        if self.clustering not in ('blobs', 'returns'):
            raise ValueError(f"clustering must be 'blobs' or 'returns', got {self.clustering!r}")
        if self.connectivity not in _CONNECTIVITY:
            raise ValueError(f'connectivity must be 8 or 4, got {self.connectivity}')


def detect(geometry: ImageGeometry, pixels: npt.NDArray, params: DetectorParams
           ) -> tuple[FloatArray, FloatArray]:
    """Contacts ``(range [m], bearing [rad, + starboard])``, shape (k,) each, of one image
    ``pixels`` (shape (beams, bins) of ``geometry``). :class:`.image.ImageError` for a
    non-finite pixel, or in ``returns`` mode one that is not a whole count <= :data:`MAX_RETURNS`."""
    if pixels.shape != (geometry.beams, geometry.bins):
        raise ImageError(f'data: expected {geometry.beams} x {geometry.bins} pixels, got '
                         f'{pixels.shape[0]} x {pixels.shape[1]}')
    if pixels.dtype.kind == 'f' and not np.isfinite(pixels).all():
        row, col = np.argwhere(~np.isfinite(pixels))[0]
        raise ImageError(f'data: expected finite intensities, got {pixels[row, col]} at row {row}, '
                         f'column {col}')
    flat = np.flatnonzero(pixels >= params.threshold)  # row-major: port to starboard, near to far
    if flat.size == 0:
        return np.empty(0), np.empty(0)
    rows, cols = np.divmod(flat, geometry.bins)
    values = pixels.reshape(-1)[flat]
    if params.clustering == 'returns':
        return _returns(geometry, values, rows, cols)
    return _blobs(geometry, flat, values.astype(np.float64), rows, cols, params.connectivity)


def _returns(geometry: ImageGeometry, values: npt.NDArray, rows: npt.NDArray[np.intp],
             cols: npt.NDArray[np.intp]) -> tuple[FloatArray, FloatArray]:
    """Every counted return back at its cell (the inverse of :func:`.image.render`)."""
    counts = values.astype(np.float64)
    bad = (counts != np.floor(counts)) | (counts > MAX_RETURNS)
    if bad.any():
        k = int(np.flatnonzero(bad)[0])
        raise ImageError(f'data: clustering returns expects whole counts of returns up to '
                         f'{MAX_RETURNS}, got {values[k]} at row {rows[k]}, column {cols[k]}')
    n = counts.astype(np.intp)
    return geometry.range(np.repeat(cols, n)), geometry.bearing(np.repeat(rows, n))


def _blobs(geometry: ImageGeometry, flat: npt.NDArray[np.intp], weight: FloatArray,
           rows: npt.NDArray[np.intp], cols: npt.NDArray[np.intp], connectivity: int
           ) -> tuple[FloatArray, FloatArray]:
    """One contact per connected blob, at its near face (see the module docstring), blobs in
    the order of their first cell (row-major: port to starboard).

    Works on runs: the cells of one beam in consecutive bins (a blob of w beams is about w
    runs, whatever its depth in range), joined beam to beam where they touch, in plain Python
    over the few runs of a ping, where numpy's per-call cost would dominate."""
    brk = np.flatnonzero(np.diff(flat) != 1) + 1  # a run ends at a gap or a row's end
    brk = np.union1d(brk, np.flatnonzero(np.diff(rows) != 0) + 1)
    first = np.concatenate(([0], brk)).tolist()
    last = (np.concatenate((brk, [flat.size])) - 1).tolist()
    r_of, c0_of, c1_of = rows[first].tolist(), cols[first].tolist(), cols[last].tolist()
    w_of = weight[first].tolist()  # the weight of each run's nearest cell
    blob = _join(r_of, c0_of, c1_of, 1 if connectivity == 8 else 0)
    near: dict[int, int] = {}
    for b, c0 in zip(blob, c0_of):  # blobs in order of their first run (row-major)
        if c0 < near.get(b, geometry.bins):
            near[b] = c0
    face: dict[int, list[tuple[int, float]]] = {b: [] for b in near}
    for b, r, c0, w in zip(blob, r_of, c0_of, w_of):
        if c0 == near[b]:
            face[b].append((r, w))
    brg = [float(cells[0][0]) if len(cells) == 1
           else sum(r * w for r, w in cells) / sum(w for _, w in cells) for cells in face.values()]
    return (geometry.range(np.fromiter(near.values(), dtype=np.intp, count=len(near))),
            geometry.bearing(np.asarray(brg)))


def _join(rows: list[int], c0: list[int], c1: list[int], corner: int) -> list[int]:
    """Each run's blob (the index of the blob's first run; runs in row-major order): runs of
    neighbouring rows whose bins overlap, or touch at a corner when ``corner`` is 1, are one
    blob (union-find, the smaller index the root)."""
    parent = list(range(len(rows)))

    def root(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    prev_lo = prev_hi = 0  # the runs of the row above: [prev_lo, prev_hi)
    lo = 0
    for k, r in enumerate(rows):
        if k and r != rows[k - 1]:
            prev_lo, prev_hi, lo = (lo, k, k) if r == rows[k - 1] + 1 else (k, k, k)
        for j in range(prev_lo, prev_hi):
            if c0[j] <= c1[k] + corner and c1[j] >= c0[k] - corner:
                a, b = root(j), root(k)
                if a != b:
                    parent[max(a, b)] = min(a, b)
    return [root(k) for k in range(len(rows))]

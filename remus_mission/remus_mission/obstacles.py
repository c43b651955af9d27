"""Obstacles as point sets, the way the thesis builds them (Appendix A).

A ``width x length`` obstacle at corner (north, east) is a grid of points 1 m apart: ``width``
points towards north and ``length`` towards east (the appendix's ``owidth`` along X and
``olgth`` along Y). A spec may instead list its points.

An obstacle may move (issue 12, item 7): ``velocity: [vn, ve]`` [m/s] or ``track: {speed,
waypoints}`` (:mod:`remus_sonar.motion`), the whole cluster displaced rigidly from where it is
written (its place at t = 0). Planar scenarios only.

A 3-D scenario's :class:`World` adds the solid shapes of :mod:`remus_sonar.world` (sampled into
points) and the seabed; its 2-D clusters stand at the start depth (see :func:`compile_world`).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Literal, Sequence

import numpy as np
import numpy.typing as npt

from remus_sonar.motion import ConstantVelocity, Motion, WaypointTrack
from remus_sonar.world import Seabed, Shape, sample_obstacles

__all__ = ['Obstacle', 'ObstacleSpec', 'World', 'compile_obstacles', 'compile_world',
           'points_at']


@dataclass(frozen=True)
class ObstacleSpec:
    """An obstacle as written in a scenario: a ``width x length`` cluster at a corner, or points.

    ``north``/``east`` [m] is the cluster's south-west corner (its first point); ``width`` and
    ``length`` count points (1 m apart) along north and east; ``spacing`` [m] changes the pitch.
    ``target_strength`` [dB] is what the realistic sonar's detection sees of each of its points
    (None: the sonar's default; remus_sonar.realism). ``velocity`` ``[vn, ve]`` [m/s] or
    ``track`` (a :class:`~remus_sonar.motion.WaypointTrack`) make it move; neither: it stands.
    """

    name: str = ''
    north: float | None = None
    east: float | None = None
    width: int = 1
    length: int = 1
    spacing: float = 1.0
    points: tuple[tuple[float, float], ...] = ()
    target_strength: float | None = None
    velocity: tuple[float, float] | None = None
    track: WaypointTrack | None = None

    def __post_init__(self) -> None:
        has_corner = self.north is not None and self.east is not None
        if has_corner == bool(self.points):
            raise ValueError('an obstacle needs either north and east (a cluster) or points, not both')
        if self.width < 1 or self.length < 1:
            raise ValueError(f'width and length must be >= 1, got {self.width} x {self.length}')
        if self.spacing <= 0.0:
            raise ValueError(f'spacing must be > 0 m, got {self.spacing}')
        if self.velocity is not None and self.track is not None:
            raise ValueError('give an obstacle a velocity or a track, not both')

    @property
    def motion(self) -> Motion | None:
        """How it moves (:mod:`remus_sonar.motion`); None: it stands still."""
        if self.velocity is not None:
            return ConstantVelocity(*self.velocity)
        return self.track


@dataclass(frozen=True)
class Obstacle:
    """A compiled obstacle: ``points`` shape (n, 2), NED [m]."""

    name: str
    points: npt.NDArray[np.float64]


def cluster_points(spec: ObstacleSpec, layout: Literal['grid', 'appendix']) -> npt.NDArray[np.float64]:
    """The points of a cluster in the appendix's order (length outer, width inner).

    ``appendix`` keeps Appendix A's branch for ``width == 1``: it appends the corner point
    ``length`` times instead of a column of points.
    """
    assert spec.north is not None and spec.east is not None
    rows = []
    for pp in range(spec.length):
        if spec.width == 1 and layout == 'appendix':
            rows.append((spec.north, spec.east))
            continue
        for q in range(spec.width):
            rows.append((spec.north + q * spec.spacing, spec.east + pp * spec.spacing))
    return np.array(rows, dtype=np.float64)


def compile_obstacles(specs: Sequence[ObstacleSpec], layout: Literal['grid', 'appendix']
                      ) -> tuple[Obstacle, ...]:
    """Turn scenario specs into point sets; unnamed obstacles are called ``obstacle N`` (1-based)."""
    out = []
    for i, spec in enumerate(specs):
        pts = (np.array(spec.points, dtype=np.float64).reshape(-1, 2) if spec.points
               else cluster_points(spec, layout))
        out.append(Obstacle(spec.name or f'obstacle {i + 1}', pts))
    return tuple(out)


@dataclass(frozen=True)
class World:
    """What a 3-D run meets: obstacle ``points`` shape (n, 3) NED ``[north, east, depth]`` [m],
    ``owner`` (n,) the index into ``names`` of each point, and the ``seabed`` (None: open water).
    ``shapes`` are the solid shapes as given (in file order), for plots."""

    names: tuple[str, ...]
    points: npt.NDArray[np.float64]
    owner: npt.NDArray[np.intp]
    seabed: Seabed | None
    shapes: tuple[Shape, ...] = ()


def compile_world(planar: Sequence[Obstacle], shapes: Sequence[Shape], shape_names: Sequence[str],
                  seabed: Seabed | None, *, depth: float, spacing: float = 1.0) -> World:
    """The 3-D world: the 2-D clusters ``planar`` as points at ``depth`` [m] (the start depth:
    a thesis obstacle is met level), then each shape sampled ``spacing`` [m] apart (points below
    the seabed dropped, :func:`remus_sonar.world.sample_obstacles`)."""
    parts = [np.column_stack([o.points, np.full(len(o.points), depth)]) for o in planar]
    owners = [np.full(len(o.points), i, dtype=np.intp) for i, o in enumerate(planar)]
    sampled = sample_obstacles(list(shapes), spacing=spacing, seabed=seabed)
    parts.append(sampled.points)
    owners.append(sampled.shape + len(planar))
    return World(tuple(o.name for o in planar) + tuple(shape_names),
                 np.ascontiguousarray(np.vstack(parts)), np.concatenate(owners), seabed, tuple(shapes))


def points_at(obstacles: Sequence[Obstacle], motions: Sequence[Motion | None], t: float
              ) -> list[npt.NDArray[np.float64]]:
    """Each obstacle's points (shape (n, 2) NED [m]) at ``t`` [s]; ``motions`` one per obstacle
    (None: it stands, its points as they are)."""
    out = []
    for o, m in zip(obstacles, motions):
        if m is None:
            out.append(o.points)
        else:
            d_north, d_east = m.displacement(t)
            out.append(o.points + np.array([d_north, d_east]))
    return out

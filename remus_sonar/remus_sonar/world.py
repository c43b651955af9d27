"""The world the 3-D sonar senses: obstacle shapes with vertical extent, and the seabed.

Frames and units: NED [m], depth ``z`` positive down; a shape's ``top`` and ``bottom`` are
depths, so ``top < bottom``. Angles in radians (degrees only in :func:`obstacle_from_mapping`,
the YAML edge).

Shapes are *sampled* into sonar-visible points (:func:`sample_obstacles`), as the thesis
models a w x l obstacle as points 1 m apart (Appendix A): the sonar stays a point detector
(every point in the fan is a contact), the avoidance law keeps weighting contacts point by
point, and the 2-D ping's grid index (grid.py) serves the 3-D ping unchanged. The seabed is
not sampled: it is met by beams (:meth:`FlatSeabed.ray_range` and its siblings), analytically
for flat and plane seabeds, by marching for a gridded one. The file format of
:class:`GridSeabed` (ESRI ASCII grid) and the sampling are described in docs/world.md.
Obstacles that move (planar scenarios, issue 12) are :mod:`.motion`'s.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping, NamedTuple, Sequence, TypeVar, Union

import numpy as np
import numpy.typing as npt

from remus_msgs_py.params import ConfigError, build

from .bathymetry import GridSeabed

__all__ = ['BoxObstacle', 'CylinderObstacle', 'FlatSeabed', 'GridSeabed', 'ObstaclePoints',
           'PlaneSeabed', 'PointObstacle', 'Seabed', 'Shape', 'obstacle_from_mapping',
           'sample_obstacles', 'seabed_from_mapping']

FloatArray = npt.NDArray[np.float64]


def _refuse_unless(ok: bool, shape: object, name: str, problem: str) -> None:
    if not ok:
        raise ConfigError(type(shape).__name__, name, problem)


def _finite(shape: object, *names: str) -> None:
    for name in names:
        value = getattr(shape, name)
        _refuse_unless(math.isfinite(value), shape, name, f'expected a finite number, got {value}')


def _vertical(shape: Any) -> None:
    _refuse_unless(shape.top < shape.bottom, shape, 'top',
                   f'{shape.top} m is not above bottom {shape.bottom} m '
                   '(depths, positive down: top < bottom)')


@dataclass(frozen=True)
class PointObstacle:
    """One sonar-visible point at NED ``(north, east, depth)`` [m]."""

    north: float
    east: float
    depth: float

    def __post_init__(self) -> None:
        _finite(self, 'north', 'east', 'depth')

    def sample(self, spacing: float = 1.0) -> FloatArray:
        """The point itself, shape (1, 3) ``[north, east, depth]``."""
        return np.array([[self.north, self.east, self.depth]], dtype=np.float64)


@dataclass(frozen=True)
class BoxObstacle:
    """A box from depth ``top`` to ``bottom`` [m] over a ``width x length`` [m] rectangle.

    ``(north, east)`` is the corner the 2-D clusters start from (south-west at ``heading`` 0):
    ``width`` runs along north and ``length`` along east, both turned by ``heading`` [rad,
    clockwise from north] about that corner. A 2-D cluster of ``w x l`` points ``s`` apart is
    the box ``(w - 1) s x (l - 1) s``. A zero width or length is a wall.
    """

    north: float
    east: float
    width: float
    length: float
    top: float
    bottom: float
    heading: float = 0.0

    def __post_init__(self) -> None:
        _finite(self, 'north', 'east', 'width', 'length', 'top', 'bottom', 'heading')
        for name in ('width', 'length'):
            _refuse_unless(getattr(self, name) >= 0.0, self, name,
                           f'expected >= 0 m, got {getattr(self, name)}')
        _vertical(self)

    def sample(self, spacing: float = 1.0) -> FloatArray:
        """Points on the six faces, at most ``spacing`` [m] apart, shape (n, 3).

        A lattice of ``ceil(extent / spacing) + 1`` nodes per edge, kept where it lies on a
        face (every node of the top and bottom faces, the rim between): each edge and corner
        once, levels from the top down, along width then length within a level.
        """
        nu, nv, nz = (_divisions(x, spacing) for x in (self.width, self.length,
                                                        self.bottom - self.top))
        u, v = np.meshgrid(np.linspace(0.0, self.width, nu + 1),
                           np.linspace(0.0, self.length, nv + 1), indexing='ij')
        i, j = np.meshgrid(np.arange(nu + 1), np.arange(nv + 1), indexing='ij')
        rim = (i == 0) | (i == nu) | (j == 0) | (j == nv)
        levels = np.linspace(self.top, self.bottom, nz + 1)
        c, s = math.cos(self.heading), math.sin(self.heading)
        parts = []
        for k, z in enumerate(levels):
            keep = slice(None) if k in (0, nz) else rim
            uu, vv = u[keep].ravel(), v[keep].ravel()
            parts.append(np.column_stack([self.north + uu * c - vv * s,
                                          self.east + uu * s + vv * c, np.full(uu.size, z)]))
        return np.vstack(parts)


@dataclass(frozen=True)
class CylinderObstacle:
    """A vertical cylinder of ``radius`` [m] about ``(north, east)`` from depth ``top`` to
    ``bottom`` [m] (a mooring, a pile, a wreck's mast)."""

    north: float
    east: float
    radius: float
    top: float
    bottom: float

    def __post_init__(self) -> None:
        _finite(self, 'north', 'east', 'radius', 'top', 'bottom')
        _refuse_unless(self.radius > 0.0, self, 'radius', f'expected > 0 m, got {self.radius}')
        _vertical(self)

    def sample(self, spacing: float = 1.0) -> FloatArray:
        """Points on the wall and both caps, at most about ``spacing`` [m] apart, shape (n, 3).

        Wall: ``max(3, ceil(2 pi r / spacing))`` points per level, the first due north, then
        clockwise, on ``ceil((bottom - top) / spacing) + 1`` levels. Caps: the centre and
        concentric rings ``r / ceil(r / spacing)`` apart inside the rim.
        """
        n_wall = max(3, math.ceil(2.0 * math.pi * self.radius / spacing))
        a = 2.0 * math.pi * np.arange(n_wall) / n_wall
        levels = np.linspace(self.top, self.bottom, _divisions(self.bottom - self.top, spacing) + 1)
        rn = np.tile(self.radius * np.cos(a), levels.size)
        re = np.tile(self.radius * np.sin(a), levels.size)
        rz = np.repeat(levels, n_wall)
        n_rings = _divisions(self.radius, spacing)
        cap_n, cap_e = [np.zeros(1)], [np.zeros(1)]
        for q in range(1, n_rings):
            rho = self.radius * q / n_rings
            b = 2.0 * math.pi * np.arange(max(3, math.ceil(2.0 * math.pi * rho / spacing)))
            b /= b.size
            cap_n.append(rho * np.cos(b))
            cap_e.append(rho * np.sin(b))
        cn, ce = np.concatenate(cap_n), np.concatenate(cap_e)
        north = np.concatenate([rn, cn, cn]) + self.north
        east = np.concatenate([re, ce, ce]) + self.east
        depth = np.concatenate([rz, np.full(cn.size, self.top), np.full(cn.size, self.bottom)])
        return np.column_stack([north, east, depth])


Shape = Union[PointObstacle, BoxObstacle, CylinderObstacle]


def _divisions(extent: float, spacing: float) -> int:
    return max(0, math.ceil(extent / spacing - 1e-9))  # 10 m at 1 m: 10, not 11 from round-off


class ObstaclePoints(NamedTuple):
    """Sampled shapes: ``points`` shape (n, 3) NED ``[north, east, depth]`` [m]; ``shape`` (n,)
    the index of the shape each point samples."""

    points: FloatArray
    shape: npt.NDArray[np.intp]


def sample_obstacles(shapes: Sequence[Shape], *, spacing: float = 1.0,
                     seabed: 'Seabed | None' = None) -> ObstaclePoints:
    """Every shape's surface points, in shape order; with a ``seabed``, points below it (buried)
    are dropped. ``spacing`` [m] > 0 is the largest gap between neighbouring points (1 m, as
    the thesis's clusters)."""
    if not spacing > 0.0 or not math.isfinite(spacing):
        raise ValueError(f'spacing must be a finite number > 0 m, got {spacing}')
    parts = [s.sample(spacing) for s in shapes]
    pts = np.vstack(parts) if parts else np.empty((0, 3))
    owner = np.repeat(np.arange(len(parts), dtype=np.intp), [len(p) for p in parts])
    if seabed is not None and len(pts):
        with np.errstate(invalid='ignore'):
            buried = pts[:, 2] > seabed.depth_at(pts[:, 0], pts[:, 1])  # NaN (uncovered): kept
        pts, owner = pts[~buried], owner[~buried]
    return ObstaclePoints(pts, owner)


def _surface(depth: Any) -> Any:
    return float(depth) if np.ndim(depth) == 0 else np.asarray(depth, dtype=np.float64)


@dataclass(frozen=True)
class FlatSeabed:
    """A level seabed at ``depth`` [m]."""

    depth: float

    def __post_init__(self) -> None:
        _finite(self, 'depth')

    def depth_at(self, north: Any, east: Any) -> Any:
        """Seabed depth [m] under ``(north, east)`` [m]: a float, or an array of their shape."""
        return _surface(np.full(np.broadcast(north, east).shape, self.depth))

    def covers(self, north_min: float, north_max: float, east_min: float, east_max: float) -> bool:
        """A flat seabed covers everywhere."""
        return True

    def require_covers(self, north_min: float, north_max: float, east_min: float,
                       east_max: float) -> None:
        """Nothing to refuse: a flat seabed covers every area."""

    def ray_range(self, north: Any, east: Any, depth: Any, d_north: FloatArray, d_east: FloatArray,
                  d_depth: FloatArray, reach: Any, step: float = 0.0) -> FloatArray:
        """:meth:`PlaneSeabed.ray_range` with no slope: the altitude over the ray's downward rate."""
        return PlaneSeabed(self.depth).ray_range(north, east, depth, d_north, d_east, d_depth, reach)


@dataclass(frozen=True)
class PlaneSeabed:
    """A sloping seabed: depth ``depth0 + slope_north * north + slope_east * east`` [m].

    Slopes are metres of depth per metre (positive: deeper towards north / east).
    """

    depth0: float
    slope_north: float = 0.0
    slope_east: float = 0.0

    def __post_init__(self) -> None:
        _finite(self, 'depth0', 'slope_north', 'slope_east')

    def depth_at(self, north: Any, east: Any) -> Any:
        """Seabed depth [m] under ``(north, east)`` [m]: a float, or an array of their shape."""
        return _surface(self.depth0 + self.slope_north * np.asarray(north, dtype=np.float64)
                        + self.slope_east * np.asarray(east, dtype=np.float64))

    def covers(self, north_min: float, north_max: float, east_min: float, east_max: float) -> bool:
        """A plane covers everywhere."""
        return True

    def require_covers(self, north_min: float, north_max: float, east_min: float,
                       east_max: float) -> None:
        """Nothing to refuse: a plane covers every area."""

    def ray_range(self, north: Any, east: Any, depth: Any, d_north: FloatArray, d_east: FloatArray,
                  d_depth: FloatArray, reach: Any, step: float = 0.0) -> FloatArray:
        """Range [m] along each unit ray (from ``(north, east, depth)``, direction ``d_*``) to
        the seabed, NaN beyond ``reach`` [m] or never; 0 from a sonar at or below the seabed.
        Exact: the gap below the sonar over the rate the ray closes it. ``step`` is unused."""
        gap = (self.depth0 + self.slope_north * north + self.slope_east * east) - depth
        closing = d_depth - self.slope_north * d_north - self.slope_east * d_east
        with np.errstate(divide='ignore', invalid='ignore'):
            r = np.where(gap <= 0.0, 0.0, gap / closing)
        return np.where((gap <= 0.0) | ((closing > 0.0) & (r <= reach)), r, np.nan)


Seabed = Union[FlatSeabed, PlaneSeabed, GridSeabed]
"""Any seabed; each has ``depth_at``, ``covers``, ``require_covers`` and ``ray_range``."""

_SHAPES: dict[str, type] = {'point': PointObstacle, 'box': BoxObstacle,
                            'cylinder': CylinderObstacle}


def obstacle_from_mapping(data: Mapping[str, Any], source: str, field_path: str) -> Shape:
    """A shape from YAML: ``shape: point|box|cylinder`` plus its fields (a box's ``heading_deg``
    in degrees); errors name ``source`` and ``field_path`` (e.g. ``obstacles[2].top``)."""
    if not isinstance(data, Mapping) or data.get('shape') not in _SHAPES:
        got = data.get('shape') if isinstance(data, Mapping) else data
        raise ConfigError(source, f'{field_path}.shape',
                          f'expected one of {sorted(_SHAPES)}, got {got!r}')
    cls = _SHAPES[data['shape']]
    body = {k: v for k, v in data.items() if k not in ('shape', 'heading_deg')}
    if cls is BoxObstacle and 'heading_deg' in data:
        deg = build(_Degrees, {'heading_deg': data['heading_deg']}, source, field_path)
        body['heading'] = math.radians(deg.heading_deg)
    return _shape_errors(cls, body, source, field_path, also=('shape', 'heading_deg'))


T = TypeVar('T')


def _shape_errors(cls: type[T], body: Mapping[str, Any], source: str, field_path: str, *,
                  also: tuple[str, ...] = ()) -> T:
    """``build(cls, ..)``, with a value's own check (a ConfigError naming the class) re-raised
    as ``source: field_path.field: problem``."""
    try:
        return build(cls, body, source, field_path, also=also)
    except ConfigError as exc:
        inner = exc.__context__  # build re-raises __post_init__'s error without its source
        if isinstance(inner, ConfigError) and inner.source == cls.__name__:
            raise ConfigError(source, f'{field_path}.{inner.field}', inner.problem) from None
        raise


@dataclass(frozen=True)
class _Degrees:
    heading_deg: float


def seabed_from_mapping(data: Mapping[str, Any], source: str, field_path: str = 'seabed', *,
                        base_dir: Path | None = None) -> Seabed:
    """A seabed from YAML: ``{flat: depth}``, ``{plane: {depth0, slope_north, slope_east}}`` or
    ``{grid: file.asc, values: depth|elevation}`` (a relative file is read from ``base_dir``).
    Errors name ``source`` and the field; a bad grid file's errors name that file and line."""
    if not isinstance(data, Mapping) or len({'flat', 'plane', 'grid'} & set(data)) != 1:
        raise ConfigError(source, field_path, 'expected exactly one of flat, plane or grid')
    if 'flat' in data:
        return FlatSeabed(build(_Flat, data, source, field_path).flat)
    if 'plane' in data:
        return _shape_errors(PlaneSeabed, data['plane'], source, f'{field_path}.plane')
    spec = build(_Grid, data, source, field_path)
    path = Path(spec.grid)
    if base_dir is not None and not path.is_absolute():
        path = base_dir / path
    if not path.is_file():
        raise ConfigError(source, f'{field_path}.grid', f'no such bathymetry file: {path}')
    return GridSeabed.load(path, values=spec.values)


@dataclass(frozen=True)
class _Flat:
    flat: float


@dataclass(frozen=True)
class _Grid:
    grid: str
    values: str = 'depth'

    def __post_init__(self) -> None:
        if self.values not in ('depth', 'elevation'):
            raise ValueError(f"values: expected 'depth' or 'elevation', got {self.values!r}")

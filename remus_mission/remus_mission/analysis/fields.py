"""Seeded random obstacle fields around a mission's track, for Monte Carlo batches.

The generator, in words (every draw from the one ``numpy.random.Generator`` passed in, in this
order, so a field is a pure function of the seed):

1. the number of clusters k, uniform on ``clusters = (k_min, k_max)`` (inclusive);
2. for each cluster: a leg, chosen with probability proportional to its length (leg 0 runs
   from the start to waypoint 0); a position along it, uniform on [0, 1] of its length; a
   signed lateral offset, uniform on [-corridor, +corridor] m, perpendicular to the leg;
   a width and a length in points, uniform on ``width`` and ``length`` (inclusive);
3. the cluster (a width x length grid ``spacing`` m apart, as Appendix A builds obstacles) is
   centred on that point; a centre within ``keep_clear`` m of the start or of any waypoint is
   redrawn (step 2 again), at most 1000 times.

Per-run seeds come from one base seed: run i uses ``SeedSequence(seed, spawn_key=(i,))``, which is
``SeedSequence(seed).spawn(n)[i]``, so run i's field does not depend on how many runs there are
and can be rebuilt alone (``remus-sim batch ... --export-run i``).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from ..obstacles import ObstacleSpec

__all__ = ['FieldError', 'FieldSpec', 'parse_field', 'random_field', 'run_generator']


class FieldError(ValueError):
    """A field specification that cannot be used; the message names the key and the value."""


@dataclass(frozen=True)
class FieldSpec:
    """How random fields are drawn (see the module docstring); lengths in metres."""

    clusters: tuple[int, int] = (3, 3)
    width: tuple[int, int] = (1, 5)
    length: tuple[int, int] = (1, 5)
    corridor: float = 10.0
    keep_clear: float = 15.0
    spacing: float = 1.0

    def __post_init__(self) -> None:
        for name in ('clusters', 'width', 'length'):
            lo, hi = getattr(self, name)
            if lo > hi or lo < (0 if name == 'clusters' else 1):
                raise FieldError(f'field {name}: expected MIN:MAX with '
                                 f"{'0' if name == 'clusters' else '1'} <= MIN <= MAX, got {lo}:{hi}")
        if self.corridor < 0.0 or self.keep_clear < 0.0 or self.spacing <= 0.0:
            raise FieldError('field corridor and keep_clear must be >= 0 m and spacing > 0 m, got '
                             f'{self.corridor}, {self.keep_clear}, {self.spacing}')

    def describe(self) -> str:
        """The spec in the syntax :func:`parse_field` reads."""
        return (f'clusters={self.clusters[0]}:{self.clusters[1]},width={self.width[0]}:{self.width[1]},'
                f'length={self.length[0]}:{self.length[1]},corridor={self.corridor:g},'
                f'keep_clear={self.keep_clear:g},spacing={self.spacing:g}')


def parse_field(text: str) -> FieldSpec:
    """Read ``key=value,...`` (e.g. ``clusters=2:6,width=1:5,corridor=10``); ranges as MIN:MAX.

    A single integer N for a range means N:N. Raises :class:`FieldError` naming the bad item.
    """
    kwargs: dict[str, object] = {}
    ints = ('clusters', 'width', 'length')
    floats = ('corridor', 'keep_clear', 'spacing')
    for item in filter(None, (s.strip() for s in text.split(','))):
        key, sep, value = item.partition('=')
        key = key.strip()
        if not sep:
            raise FieldError(f'field item {item!r}: expected KEY=VALUE')
        try:
            if key in ints:
                lo, _, hi = value.partition(':')
                kwargs[key] = (int(lo), int(hi or lo))
            elif key in floats:
                kwargs[key] = float(value)
            else:
                raise FieldError(f'field key {key!r}: unknown (expected one of: '
                                 f"{', '.join(ints + floats)})")
        except ValueError as exc:
            if isinstance(exc, FieldError):
                raise
            raise FieldError(f'field {key}: cannot read {value!r} '
                             f"({'MIN:MAX integers' if key in ints else 'a number'} expected)") from None
    return FieldSpec(**kwargs)  # type: ignore[arg-type]


def run_generator(seed: int, run: int) -> np.random.Generator:
    """The generator of run ``run`` of a batch with base ``seed`` (PCG64, spawned child)."""
    return np.random.Generator(np.random.PCG64(np.random.SeedSequence(seed, spawn_key=(run,))))


def random_field(spec: FieldSpec, start: tuple[float, float],
                 waypoints: Sequence[tuple[float, float]], rng: np.random.Generator
                 ) -> tuple[ObstacleSpec, ...]:
    """Draw one field around the legs start -> waypoint 0 -> ... (NED [m]); see the module doc."""
    origins = [tuple(start)] + [tuple(w) for w in waypoints[:-1]]
    legs = [(o, tuple(w)) for o, w in zip(origins, waypoints)]
    lengths = np.array([math.hypot(w[0] - o[0], w[1] - o[1]) for o, w in legs])
    if lengths.sum() <= 0.0:
        raise FieldError('field: the track has no length to place obstacles along')
    prob = lengths / lengths.sum()
    marks = [tuple(start)] + [tuple(w) for w in waypoints]
    k = int(rng.integers(spec.clusters[0], spec.clusters[1] + 1))
    out = []
    for c in range(k):
        for _ in range(1000):
            leg = int(rng.choice(len(legs), p=prob))
            along = float(rng.uniform(0.0, 1.0))
            offset = float(rng.uniform(-spec.corridor, spec.corridor))
            width = int(rng.integers(spec.width[0], spec.width[1] + 1))
            length = int(rng.integers(spec.length[0], spec.length[1] + 1))
            (on, oe), (wn, we) = legs[leg]
            ln = lengths[leg]
            un, ue = ((wn - on) / ln, (we - oe) / ln) if ln > 0 else (1.0, 0.0)
            cn = on + along * (wn - on) - offset * ue  # offset > 0 is to starboard of the leg
            ce = oe + along * (we - oe) + offset * un
            if all(math.hypot(cn - m[0], ce - m[1]) >= spec.keep_clear for m in marks):
                break
        else:
            raise FieldError(f'field: could not place cluster {c + 1} farther than keep_clear='
                             f'{spec.keep_clear:g} m from the start and every waypoint')
        out.append(ObstacleSpec(name=f'cluster {c + 1}',
                                north=round(float(cn) - 0.5 * (width - 1) * spec.spacing, 6),
                                east=round(float(ce) - 0.5 * (length - 1) * spec.spacing, 6),
                                width=width, length=length, spacing=spec.spacing))
    return tuple(out)

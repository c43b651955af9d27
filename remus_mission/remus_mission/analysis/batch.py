"""Monte Carlo batches: seeded random obstacle fields x parameter sweeps, on every core.

A :class:`BatchPlan` is a base scenario (fully resolved), the sweeps (:mod:`.sweep`), a field
spec (:mod:`.fields`; ``None`` keeps the scenario's own obstacles), ``runs`` replicates per
combination and a base ``seed``. Row ``k`` of the result is combination ``k // runs``,
replicate ``i = k % runs``; replicate i draws its field from ``run_generator(seed, i)``, so
every combination sees the same fields (common random numbers: a parameter's effect is not
mixed with field-to-field scatter) and any row can be rebuilt alone (:func:`export_run`).
With the realistic sonar on, replicate i also draws its pings with its own seed,
:func:`sonar_seed` (the scenario's ``seed`` + 2**32 x the batch seed + i), again the same in
every combination; the exported row carries it as its ``seed``.

The runs are cut into fixed chunks of ``chunk`` replicates, each simulated by the batch core
(:mod:`.batch_core`) in one call; an executor (:mod:`.executors`: this process, a local process
pool, a Dask cluster) runs them and they are put back in row order. The chunks do not depend on
the engine or the number of workers, so the rows are identical for any of them. A 3-D
scenario (``vertical: true``) runs through :mod:`.batch_core3d`; its fields stand at the start
depth and its rows add :data:`ROW_FIELDS3D` (docs/vertical-plane.md, "Batch").
"""
from __future__ import annotations

import csv
import dataclasses
import math
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Mapping, Sequence

import numpy as np

from remus_msgs_py.params import ConfigError
from remus_sonar.gated3d import compile_fan3d
from remus_sonar.sonar import Sonar

from ..obstacles import compile_obstacles, compile_world
from ..runner import Simulation, compile_scenario
from ..runner3d import Simulation3D, compile_scenario3d
from ..scenario import Scenario, resolved_mapping, scenario_from_mapping
from .batch_core import simulate_fleet
from .batch_core3d import BatchResult3D, simulate_fleet3d
from .executors import Executor, local_executor
from .fields import FieldSpec, random_field, run_generator
from .fleet import pack
from .fleet3d import pack3d
from .sweep import Sweep, SweepError, combinations, overrides_for

__all__ = ['BatchPlan', 'ROW_FIELDS', 'ROW_FIELDS3D', 'export_run', 'make_plan', 'run_batch',
           'sonar_seed', 'summarize_rows', 'write_rows']

ROW_FIELDS = ('run', 'combination', 'replicate', 'seed', 'outcome', 'completed', 'collision',
              'mission_time', 'duration', 'waypoints_reached', 'clearance', 'rudder_reversals',
              'rudder_reversals_deadband', 'saturated_fraction', 'psi_oa_max_deg',
              'psi_oa_active_fraction', 'path_length', 'steps', 'clusters', 'points')
"""CSV columns after ``run``..``seed`` come the swept keys, then the outcome columns."""
ROW_FIELDS3D = ('depth_error_max', 'depth_error_rms', 'min_altitude', 'seabed_clearance',
                'max_pitch_deg', 'min_depth', 'max_depth', 'stern_plane_reversals_deadband',
                'stern_plane_saturated_time', 'over_time', 'around_time', 'guarded_time')
"""The columns a 3-D batch adds after :data:`ROW_FIELDS` (docs/vertical-plane.md, "Batch"):
the depth errors are the largest over the legs; ``clearance`` is the hull's 3-D clearance and
``collision`` the 3-D one (:mod:`remus_mission.metrics3d`); NaN for what a run never met."""


@dataclass(frozen=True)
class BatchPlan:
    """Everything that determines a batch's rows (module docstring)."""

    base: Mapping[str, Any]
    source: str
    sweeps: tuple[Sweep, ...]
    field: FieldSpec | None
    runs: int
    seed: int

    @property
    def combos(self) -> list[dict[str, Any]]:
        return combinations(self.sweeps)

    @property
    def total(self) -> int:
        return self.runs * len(self.combos)


def make_plan(scenario: Scenario, sweeps: Sequence[Sweep], field: FieldSpec | None, *, runs: int,
              seed: int) -> BatchPlan:
    """Check and freeze a plan: every combination must resolve against ``scenario``.

    Raises :class:`SweepError` naming the swept field on a bad key or value.
    """
    if runs < 1:
        raise SweepError(f'--runs must be >= 1, got {runs}')
    if seed < 0:
        raise SweepError(f'--seed must be >= 0, got {seed}')
    plan = BatchPlan(resolved_mapping(scenario), scenario.source, tuple(sweeps), field, runs, seed)
    for combo in plan.combos:
        _combo_scenario(plan, combo)
    return plan


def _combo_scenario(plan: BatchPlan, combo: Mapping[str, Any]) -> Scenario:
    try:
        return scenario_from_mapping(plan.base, plan.source, overrides_for(combo))
    except ConfigError as exc:
        what = ', '.join(f'{k}={v!r}' for k, v in combo.items())
        raise SweepError(f'--sweep {what}: {exc.field or "scenario"}: {exc.problem}') from None


def sonar_seed(plan: BatchPlan, s: Scenario, replicate: int) -> int:
    """The seed of replicate ``replicate``'s realistic-sonar draws: the scenario's ``seed`` +
    2**32 x the batch ``--seed`` + the replicate, so replicates differ, every combination
    shares them (common random numbers) and replicate 0 of batch seed 0 is ``remus-sim local``
    of the scenario itself."""
    return s.seed + (plan.seed << 32) + replicate


def _field_scenario(plan: BatchPlan, s: Scenario, replicate: int) -> Scenario:
    if s.sonar.realism.enabled:  # the ideal sonar draws nothing: its rows keep their seed
        s = dataclasses.replace(s, seed=sonar_seed(plan, s, replicate))
    if plan.field is None:
        return s
    specs = random_field(plan.field, (s.start.north, s.start.east),
                         [(w.north, w.east) for w in s.waypoints],
                         run_generator(plan.seed, replicate))
    obstacles = compile_obstacles(specs, s.obstacle_layout)  # type: ignore[arg-type]
    if not s.vertical or s.world is None:
        return dataclasses.replace(s, obstacles=obstacles, obstacle_specs=specs)
    # 3-D: the field replaces every obstacle (clusters and shapes) and stands at the start
    # depth, as compile_world stands a scenario's clusters; the seabed stays.
    world = compile_world(obstacles, [], [], s.world.seabed, depth=s.start.depth,
                          spacing=s.sample_spacing)
    return dataclasses.replace(s, obstacles=obstacles, obstacle_specs=specs, world=world)


def export_run(plan: BatchPlan, row: int) -> dict[str, Any]:
    """The resolved scenario of batch row ``row`` (its field as obstacles), ready for YAML."""
    if not 0 <= row < plan.total:
        raise SweepError(f'--export-run {row}: expected 0 <= N < {plan.total} (rows in this batch)')
    combo = plan.combos[row // plan.runs]
    s = _field_scenario(plan, _combo_scenario(plan, combo), row % plan.runs)
    data = resolved_mapping(s)
    data['name'] = f'{s.name}_batch_row_{row}'
    data['description'] = (f'Row {row} of remus-sim batch (seed {plan.seed}, replicate '
                           f'{row % plan.runs}, {combo or "no sweep"}) on {s.name}.')
    return data


def _chunk(job: tuple[BatchPlan, int, int, int]) -> list[dict[str, Any]]:
    """Simulate replicates [first, last) of combination ``c``; one row each."""
    plan, c, first, last = job
    combo = plan.combos[c]
    s = _combo_scenario(plan, combo)
    if s.vertical:
        return _chunk3d(plan, c, s, first, last)
    base = compile_scenario(s)
    sims: list[Simulation] = []
    for i in range(first, last):
        sf = _field_scenario(plan, s, i)
        sims.append(dataclasses.replace(base, scenario=sf, sonar=Sonar.from_params(
            s.sonar, sf.points, target_strength=sf.point_target_strength)))
    res = simulate_fleet(pack(sims))
    return [_row(plan, c, i, res, k, sims[k].scenario) for k, i in enumerate(range(first, last))]


def _row(plan: BatchPlan, c: int, i: int, res: Any, k: int, s: Scenario) -> dict[str, Any]:
    """Row of replicate ``i`` of combination ``c``: run ``k`` of the fleet's result ``res``."""
    collided, done = bool(res.collision[k]), bool(res.completed[k])
    return {
        'run': c * plan.runs + i, 'combination': c, 'replicate': i, 'seed': plan.seed,
        **plan.combos[c],
        'outcome': 'collision' if collided else ('success' if done else 'timeout'),
        'completed': done, 'collision': collided,
        'mission_time': float(res.mission_time[k]), 'duration': float(res.duration[k]),
        'waypoints_reached': int(res.waypoints_reached[k]),
        'clearance': float(res.clearance[k]),
        'rudder_reversals': int(res.rudder_reversals[k]),
        'rudder_reversals_deadband': int(res.rudder_reversals_deadband[k]),
        'saturated_fraction': float(res.saturated_fraction[k]),
        'psi_oa_max_deg': math.degrees(float(res.psi_oa_max[k])),
        'psi_oa_active_fraction': float(res.psi_oa_active_fraction[k]),
        'path_length': float(res.path_length[k]), 'steps': int(res.steps[k]),
        'clusters': len(s.obstacles), 'points': len(s.points),
    }


def _chunk3d(plan: BatchPlan, c: int, s: Scenario, first: int, last: int) -> list[dict[str, Any]]:
    """:func:`_chunk` of a 3-D combination: the 3-D batch core, the planar row plus
    :data:`ROW_FIELDS3D`; ``points`` counts the world's points (shapes sampled)."""
    base = compile_scenario3d(s)
    sims: list[Simulation3D] = []
    for i in range(first, last):
        sf = _field_scenario(plan, s, i)
        if sf is s:
            sims.append(base)
            continue
        assert sf.world is not None
        fan = compile_fan3d(s.sonar, sf.world.points, sf.world.seabed, base.sonar_reach)
        sims.append(dataclasses.replace(base, scenario=sf, fan=fan, sonar=fan.sonar,
                                        open_water=fan.open_water))
    res = simulate_fleet3d(pack3d(sims))
    rows = []
    for k, i in enumerate(range(first, last)):
        sk = sims[k].scenario
        row = _row(plan, c, i, res.planar, k, sk)
        row['points'] = len(sk.world.points) if sk.world is not None else 0
        row['clusters'] = len(sk.world.names) if sk.world is not None else 0
        row.update(_row3d(res, k))
        rows.append(row)
    return rows


def _row3d(res: BatchResult3D, k: int) -> dict[str, Any]:
    def largest(a: Any) -> float:
        seen = a[k][np.isfinite(a[k])]
        return float(seen.max()) if seen.size else math.nan
    return {
        'depth_error_max': largest(res.depth_error_max),
        'depth_error_rms': largest(res.depth_error_rms),
        'min_altitude': float(res.min_altitude[k]),
        'seabed_clearance': float(res.seabed_clearance[k]),
        'max_pitch_deg': math.degrees(float(res.max_pitch[k])),
        'min_depth': float(res.min_depth[k]), 'max_depth': float(res.max_depth[k]),
        'stern_plane_reversals_deadband': int(res.stern_plane_reversals_deadband[k]),
        'stern_plane_saturated_time': float(res.stern_plane_saturated_time[k]),
        'over_time': float(res.over_time[k]), 'around_time': float(res.around_time[k]),
        'guarded_time': float(res.guarded_time[k]),
    }


def _jobs(plan: BatchPlan, chunk: int) -> list[tuple[BatchPlan, int, int, int]]:
    return [(plan, c, a, min(a + chunk, plan.runs))
            for c in range(len(plan.combos)) for a in range(0, plan.runs, chunk)]


def default_chunk(runs: int) -> int:
    """Replicates per chunk from the plan alone (never from the worker count): a quarter of the
    runs, between 100 and 1000 (larger chunks amortise numpy's per-call cost better)."""
    return min(1000, max(100, math.ceil(runs / 4)))


def run_batch(plan: BatchPlan, *, workers: int = 1, chunk: int | None = None,
              progress: Callable[[int, int], None] | None = None,
              executor: Executor | None = None) -> list[dict[str, Any]]:
    """All rows of ``plan`` in row order; ``progress(done, total)`` as each chunk finishes.

    ``executor`` runs the chunks (:mod:`.executors`: a Dask cluster, say); by default this
    machine, on a process pool when ``workers`` > 1. Chunks finish in any order and are put
    back in row order, so the rows depend on neither (module docstring).
    ``chunk`` defaults to :func:`default_chunk`.
    """
    if chunk is None:
        chunk = default_chunk(plan.runs)
    if chunk < 1 or workers < 1:
        raise SweepError(f'--chunk and --workers must be >= 1, got {chunk} and {workers}')
    jobs = _jobs(plan, chunk)
    if executor is None:
        executor = local_executor(workers, len(jobs))
    parts: list[list[dict[str, Any]] | None] = [None] * len(jobs)
    done = 0
    for i, part in executor.map_unordered(_chunk, jobs):
        parts[i] = part
        done += len(part)
        if progress is not None:
            progress(done, plan.total)
    missing = [i for i, part in enumerate(parts) if part is None]
    if missing:  # an executor's bug, never a short CSV
        raise RuntimeError(f'{type(executor).__name__} returned no rows for chunks {missing}')
    return [row for part in parts if part is not None for row in part]


def write_rows(path: Path, rows: Sequence[Mapping[str, Any]], sweeps: Sequence[Sweep]) -> None:
    """One CSV row per run: ROW_FIELDS with the swept keys after ``seed``; floats round-trip."""
    head = list(ROW_FIELDS[:4]) + [s.key for s in sweeps] + list(ROW_FIELDS[4:])
    if rows and ROW_FIELDS3D[0] in rows[0]:  # a 3-D batch: its columns after the planar ones
        head += list(ROW_FIELDS3D)
    with open(path, 'w', newline='', encoding='utf-8') as fh:
        out = csv.writer(fh)
        out.writerow(head)
        for row in rows:
            out.writerow([_cell(row[k]) for k in head])


def _cell(v: Any) -> str:
    if isinstance(v, bool):
        return 'true' if v else 'false'
    if isinstance(v, float):
        return repr(v)
    if isinstance(v, (list, tuple)):
        return '[' + ', '.join(_cell(x) for x in v) + ']'
    return str(v)


def wilson(successes: int, n: int, z: float = 1.959963984540054) -> tuple[float, float]:
    """Wilson score interval for a binomial proportion (95 % for the default z)."""
    if n == 0:
        return (math.nan, math.nan)
    p = successes / n
    denom = 1.0 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    return (max(0.0, centre - half), min(1.0, centre + half))


def summarize_rows(rows: Sequence[Mapping[str, Any]], plan: BatchPlan) -> list[dict[str, Any]]:
    """Per combination: success rate with its Wilson 95 % interval, outcomes, percentiles.

    Success is completing the mission without a collision; the "bangs" are the rudder
    reversals counted with the metrics deadband (round-off around zero is not a bang).
    """
    out = []
    for c, combo in enumerate(plan.combos):
        mine = [r for r in rows if r['combination'] == c]
        n = len(mine)
        ok = sum(r['outcome'] == 'success' for r in mine)
        clear = np.array([r['clearance'] for r in mine])
        bangs = np.array([r['rudder_reversals_deadband'] for r in mine], dtype=float)
        times = np.array([r['mission_time'] for r in mine if r['completed']])
        lo, hi = wilson(ok, n)
        pct = (5, 25, 50, 75, 95)
        out.append({
            'combination': c, **{'params': combo}, 'runs': n, 'successes': ok,
            'success_rate': ok / n if n else math.nan, 'success_ci95': [lo, hi],
            'collisions': sum(r['outcome'] == 'collision' for r in mine),
            'timeouts': sum(r['outcome'] == 'timeout' for r in mine),
            'clearance_min': float(clear.min()) if n else math.nan,
            'clearance_percentiles': {f'p{q}': float(np.percentile(clear, q, method='inverted_cdf'))
                                      for q in pct} if n else {},
            'rudder_reversals_deadband_mean': float(bangs.mean()) if n else math.nan,
            'rudder_reversals_deadband_p95':
                float(np.percentile(bangs, 95, method='inverted_cdf')) if n else math.nan,
            'mission_time_mean': float(times.mean()) if times.size else math.nan,
        })
    return out


def format_summary_table(summary: Sequence[Mapping[str, Any]], plan: BatchPlan,
                         elapsed: float | None = None, steps: int | None = None) -> str:
    """The summary as an aligned text table, one line per combination."""
    lines = [f'batch: {plan.runs} runs x {len(plan.combos)} combination(s) on '
             f"{plan.base['name']} ({plan.base['mode']} mode), seed {plan.seed}, field "
             + (plan.field.describe() if plan.field else "the scenario's own obstacles")]
    if elapsed is not None and steps is not None:
        lines.append(f'{plan.total} runs, {steps} vehicle-steps in {elapsed:.1f} s: '
                     f'{plan.total / elapsed:.1f} runs/s, {steps / elapsed:,.0f} vehicle-steps/s')
    lines.append(f"{'#':>3s}  {'parameters':34s} {'runs':>6s} {'success':>8s} {'95% CI':>15s} "
                 f"{'coll.':>6s} {'t/o':>5s} {'clear p5':>9s} {'p50':>7s} {'p95':>7s} {'bangs':>6s}")
    for row in summary:
        params = ', '.join(f"{k.split('.')[-1]}={v}" for k, v in row['params'].items()) or '-'
        p = row['clearance_percentiles']
        lo, hi = row['success_ci95']
        lines.append(f"{row['combination']:3d}  {params[:34]:34s} {row['runs']:6d} "
                     f"{100 * row['success_rate']:7.1f}% [{100 * lo:5.1f}, {100 * hi:5.1f}]% "
                     f"{row['collisions']:6d} {row['timeouts']:5d} {p.get('p5', math.nan):9.2f} "
                     f"{p.get('p50', math.nan):7.2f} {p.get('p95', math.nan):7.2f} "
                     f"{row['rudder_reversals_deadband_mean']:6.1f}")
    return '\n'.join(lines)


class ProgressBar:
    """A one-line progress bar on a text stream (runs done, rate, time left)."""

    def __init__(self, stream: Any, width: int = 30) -> None:
        self.stream, self.width, self.start = stream, width, time.perf_counter()

    def __call__(self, done: int, total: int) -> None:
        elapsed = time.perf_counter() - self.start
        filled = int(self.width * done / max(total, 1))
        rate = done / elapsed if elapsed > 0 else 0.0
        left = (total - done) / rate if rate > 0 else 0.0
        self.stream.write(f"\r[{'#' * filled}{'.' * (self.width - filled)}] {done}/{total} runs "
                          f'{rate:6.1f} runs/s, {left:5.0f} s left')
        if done >= total:
            self.stream.write('\n')
        self.stream.flush()


__all__ += ['ProgressBar', 'default_chunk', 'format_summary_table', 'wilson']

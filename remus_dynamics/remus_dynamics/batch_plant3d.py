"""The 3-D plant step of :mod:`.plant3d` for many vehicles at once: arrays of shape (n,).

Batch twins of :func:`.plant3d.fin_angles` (fins), the speed schedule of
:func:`.plant3d.compile_vehicle3d` and :func:`.plant3d.advance3d`, in the scalar forms' order:

* :class:`ScheduleTable` gives each run the numbers of the steppers of its surge speed's
  schedule step (:data:`.plant3d.SPEED_STEP` about U_o), taken from the run's own compiled
  :class:`.plant3d.Vehicle3D` (its memoised steppers, so the very numbers the scalar step
  multiplies with) and cached per (vehicle, step);
* :func:`batch_advance3d` steps steering (:mod:`.batch`), diving and surge (:mod:`.batch_diving`)
  under the applied fins and the feed-forward thrust of the speed command (under 'exact', on
  the schedule's numbers stacked by column: a few operations on (rows, n) arrays, not dozens
  on (n,) ones).

numpy's transcendental functions may differ from ``math``'s in the last bit, so a batch run
follows the scalar one to round-off, not bit for bit.
"""
from __future__ import annotations

from typing import NamedTuple, Sequence

import numpy as np
import numpy.typing as npt

from .batch import BatchState, BatchSteering, BatchStepper, BatchZoh, batch_kinematics
from .batch_diving import (BatchDiving, BatchDivingState, BatchDivingStepper, BatchSurge,
                           batch_surge_exact)
from .diving import diving_linear, diving_zoh
from .fins import fin_step_batch
from .integrators import ExactStepper
from .model import linear_steering
from .params import FinsParams
from .plant3d import SPEED_STEP, Vehicle3D
from .surge import speed_schedule

__all__ = ['Advanced3D', 'BatchSchedule', 'ScheduleTable', 'SurgeMemo', 'batch_advance3d',
           'batch_fin_angles', 'batch_surge_step', 'batch_thrust_for_speed', 'schedule_keys']

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.intp]

_STEERING = 9   # BatchSteering's fields
_ZOH = 24       # BatchZoh: full (12) then half (12)
_DIVING = 9     # BatchDiving's fields
_DIVING_ZOH = 20
WIDTH = _STEERING + _ZOH + _DIVING + _DIVING_ZOH
_FULL, _HALF = _STEERING, _STEERING + 12
_STEERING_GAIN = tuple(base + k for col in range(4) for base, row in
                       ((_HALF, 0), (_FULL, 0), (_FULL, 1), (_HALF, 2), (_FULL, 2))
                       for k in ((3 * row + col,) if col < 3 else (9 + row,)))
"""Table columns of :attr:`BatchSchedule.steering_gain`, column by column (:func:`.batch._apply`'s
coefficients: row k of the 3x3 matrix at 3k..3k+2, the rudder's at 9 + k)."""
_DIVING_GAIN = tuple(_STEERING + _ZOH + _DIVING + (4 * row + col if col < 4 else 16 + row)
                     for col in range(5) for row in range(4))
"""Table columns of :attr:`BatchSchedule.diving_gain` (:func:`.diving.diving_zoh`'s layout:
the 4x4 matrix row by row, then the stern plane's column)."""


class BatchSchedule(NamedTuple):
    """The scheduled models of n runs, each field shape (n,): ``steering`` (current included),
    ``zoh`` the exact steering stepper's numbers (None unless 'exact'), ``diving`` and
    ``diving_zoh`` (None unless the diving stepper is 'exact').

    Under 'exact' the same numbers also come stacked by column, so that a step is a few
    operations on (rows, n) arrays: ``steering_gain`` (4, 5, n), the columns (v, r, psi,
    delta_r) of the rows v_half, v, r, psi_half, psi; ``diving_gain`` (5, 4, n), the columns
    (w, q, theta, z, delta_s) of the rows w, q, theta, z."""

    steering: BatchSteering
    zoh: BatchZoh | None
    diving: BatchDiving
    diving_zoh: tuple[FloatArray, ...] | None
    steering_gain: FloatArray | None = None
    diving_gain: FloatArray | None = None


def schedule_keys(u: FloatArray, speed: FloatArray) -> IntArray:
    """The schedule step of each surge ``u`` [m/s] about U_o ``speed``, as
    :func:`.plant3d.compile_vehicle3d` rounds it (half to even, as Python's ``round``)."""
    return np.rint((u - speed) / SPEED_STEP).astype(np.intp)


class ScheduleTable:
    """Per-run scheduled model numbers, updated as runs change schedule step.

    ``vehicles`` are the distinct compiled vehicles and ``vehicle`` (n,) each run's index into
    them; ``integrator`` the steering integrator's name (the diving one is 'euler' under
    'appendix', as :func:`.plant3d.compile_vehicle3d`). The cache holds one row per (vehicle,
    step) met: a pure function of both, so reruns stay bit-identical.
    """

    def __init__(self, vehicles: Sequence[Vehicle3D], vehicle: IntArray, integrator: str) -> None:
        self.vehicles = tuple(vehicles)
        self.integrator = integrator
        self.vehicle = np.asarray(vehicle, dtype=np.intp)
        self.speed = np.array([vehicles[k].params.speed for k in self.vehicle], dtype=np.float64)
        self.keys = np.zeros(len(self.vehicle), dtype=np.intp)
        self._rows: dict[tuple[int, int], FloatArray] = {}
        self.table = np.vstack([self._row(int(k), 0) for k in self.vehicle]).reshape(-1, WIDTH)

    def take(self, idx: IntArray) -> 'ScheduleTable':
        """The table of the runs at positions ``idx`` only (the cache is shared)."""
        out = object.__new__(ScheduleTable)
        out.vehicles, out.integrator, out._rows = self.vehicles, self.integrator, self._rows
        out.vehicle, out.speed = self.vehicle[idx], self.speed[idx]
        out.keys, out.table = self.keys[idx], self.table[idx]
        return out

    def update(self, u: FloatArray) -> bool:
        """Move every run to the schedule step of its surge ``u`` [m/s]; True if any moved."""
        keys = schedule_keys(u, self.speed)
        moved = np.flatnonzero(keys != self.keys)
        if moved.size == 0:
            return False
        self.table = self.table.copy()
        for i in moved:
            self.table[i] = self._row(int(self.vehicle[i]), int(keys[i]))
        self.keys = keys
        return True

    def schedule(self) -> BatchSchedule:
        """The current numbers as the batch steppers take them."""
        c = [np.ascontiguousarray(self.table[:, k]) for k in range(WIDTH)]
        exact = self.integrator == 'exact'
        a, b = _STEERING, _STEERING + _ZOH
        zoh = BatchZoh(tuple(c[a:a + 12]), tuple(c[a + 12:b])) if exact else None
        n = len(self.table)
        return BatchSchedule(BatchSteering(*c[:a]), zoh, BatchDiving(*c[b:b + _DIVING]),
                             tuple(c[b + _DIVING:]) if exact else None,
                             self._gain(_STEERING_GAIN, (4, 5, n)) if exact else None,
                             self._gain(_DIVING_GAIN, (5, 4, n)) if exact else None)

    def _gain(self, columns: tuple[int, ...], shape: tuple[int, int, int]) -> FloatArray:
        return np.ascontiguousarray(self.table[:, list(columns)].T).reshape(shape)

    def _row(self, vehicle: int, key: int) -> FloatArray:
        row = self._rows.get((vehicle, key))
        if row is None:
            row = self._rows[(vehicle, key)] = _schedule_row(self.vehicles[vehicle], key,
                                                             self.integrator)
        return row


def _schedule_row(v: Vehicle3D, key: int, integrator: str) -> FloatArray:
    """The numbers of step ``key``: what :func:`.plant3d.compile_vehicle3d`'s ``steering_at``
    and ``diving_at`` build their steppers from (the exact steering stepper's own matrices)."""
    p = v.params
    u = p.speed if key == 0 else p.speed + key * SPEED_STEP
    scheduled = speed_schedule(p, u)
    m = linear_steering(scheduled)
    row = np.zeros(WIDTH)
    row[:_STEERING] = (m.a11, m.a12, m.a21, m.a22, m.b1, m.b2, m.speed, v.current.north,
                       v.current.east)
    if integrator == 'exact':
        stepper = v.steering(u)
        if not isinstance(stepper, ExactStepper):
            raise ValueError(f"integrator 'exact' but the stepper is {type(stepper).__name__}")
        row[_STEERING:_STEERING + 12] = stepper.matrices.full.coefficients
        row[_STEERING + 12:_STEERING + _ZOH] = stepper.matrices.half.coefficients
    d = diving_linear(scheduled)
    b = _STEERING + _ZOH
    row[b:b + _DIVING] = (d.a11, d.a12, d.a13, d.a21, d.a22, d.a23, d.b1, d.b2, d.speed)
    if integrator == 'exact':
        row[b + _DIVING:] = diving_zoh(d, v.dt)
    return row


def batch_fin_angles(fins: FinsParams, dt: float, rudder_applied: FloatArray,
                     stern_applied: FloatArray, rudder: FloatArray, stern: FloatArray
                     ) -> tuple[FloatArray, FloatArray]:
    """:func:`.plant3d.fin_angles` per run: the applied angles [rad] after ``dt`` [s] moving
    towards the commands (a fin without lag, rate or limit applies its command itself)."""
    return (rudder if fins.rudder.is_identity else fin_step_batch(rudder_applied, rudder, dt, fins.rudder),
            stern if fins.stern.is_identity else fin_step_batch(stern_applied, stern, dt, fins.stern))


def batch_thrust_for_speed(u: FloatArray, s: BatchSurge) -> FloatArray:
    """:func:`.surge.thrust_for_speed` per run [N]: -X_u|u| u |u|."""
    return s.c * u * np.abs(u)


def batch_advance3d(steering: BatchStepper, diving: BatchDivingStepper, dt: float,
                    x: BatchState, memory: BatchState, xd: BatchDivingState, u: FloatArray,
                    rudder: FloatArray, stern: FloatArray, speed_command: FloatArray,
                    schedule: BatchSchedule, surge: BatchSurge, *, substeps: int = 1,
                    start_speed: FloatArray | None = None, memo: 'SurgeMemo | None' = None,
                    kinematics: 'Kinematics | None' = None) -> 'Advanced3D':
    """:func:`.plant3d.advance3d` per run: ``(x, memory, xd, u)`` one step on under the applied
    ``rudder`` and ``stern`` [rad] and the ``speed_command`` [m/s]; ``schedule`` holds the
    models of the steps the runs' current surge ``u`` is on (:meth:`ScheduleTable.schedule`);
    ``memo`` the last surge step (:func:`batch_surge_step`), returned updated.

    ``start_speed`` [m/s] (exact steering only; None: the schedule's): the speed of the
    kinematics at the start of the step. The scalar :class:`.integrators.ExactStepper` reuses
    the kinematics its predecessor computed at the end of the last step, which after a change of
    schedule step were taken at the previous step's speed; pass that speed to follow it.
    ``kinematics`` (exact steering only) those very kinematics, as the last step returned them
    (None: computed), so that they are computed once, as the scalar stepper does. Under 'exact'
    the schedule's stacked numbers step steering and diving here (``steering`` and ``diving``
    are then not called): the same products and sums, in the same order, as their batch steppers.
    """
    end = None
    if schedule.steering_gain is not None and start_speed is not None:
        x, end = _exact_steering(x, rudder, schedule.steering, schedule.steering_gain,
                                 dt / substeps, substeps, start_speed, kinematics)
    else:
        x, memory = steering(x, memory, rudder, schedule.steering, schedule.zoh)
    if schedule.diving_gain is not None:  # the exact diving step: x' = Phi x + Gamma delta_s
        g = schedule.diving_gain  # term by term, in the order of the scalar step
        xd = BatchDivingState(*(g[0] * xd.w + g[1] * xd.q + g[2] * xd.theta + g[3] * xd.z
                                + g[4] * stern))
    else:
        xd = diving(xd, stern, schedule.diving, schedule.diving_zoh)
    u_next, memo = batch_surge_step(u, speed_command, dt, surge,
                                    SurgeMemo.start(len(u)) if memo is None else memo)
    return Advanced3D(x, memory, xd, u_next, memo, end)


Kinematics = tuple[FloatArray, FloatArray]
"""Velocity over ground (north, east) [m/s] per run, shape (n,)."""


class Advanced3D(NamedTuple):
    """What :func:`batch_advance3d` returns: the steering state and its ``memory``, the diving
    state ``xd``, the surge ``u`` [m/s], the surge ``memo`` and the steering ``kinematics`` at
    the end of the step (exact steering; None otherwise)."""

    x: BatchState
    memory: BatchState
    xd: BatchDivingState
    u: FloatArray
    memo: 'SurgeMemo'
    kinematics: Kinematics | None


class SurgeMemo(NamedTuple):
    """The last surge step of each run, shape (n,): its inputs ``u`` [m/s] and ``command``
    [m/s] and its result ``u_next`` (NaN before the first), as :class:`.plant3d.Plant3D` keeps
    ``surged`` and ``u_next``."""

    u: FloatArray
    command: FloatArray
    u_next: FloatArray

    @staticmethod
    def start(n: int) -> 'SurgeMemo':
        return SurgeMemo(np.full(n, np.nan), np.full(n, np.nan), np.full(n, np.nan))


def batch_surge_step(u: FloatArray, speed_command: FloatArray, dt: float, surge: BatchSurge,
                     memo: SurgeMemo) -> tuple[FloatArray, SurgeMemo]:
    """The surge [m/s] after ``dt`` [s] under the feed-forward thrust of ``speed_command``, as
    :func:`.plant3d.advance3d` takes it: the same inputs as the last step give its result again
    (a run holding its speed costs nothing), the others :func:`.batch_diving.batch_surge_exact`."""
    differs = (u != memo.u) | (speed_command != memo.command)
    if not differs.any():
        return memo.u_next, memo
    changed = differs.nonzero()[0]
    u_next = memo.u_next.copy()
    part = BatchSurge(surge.c[changed], surge.mass[changed])
    u_next[changed] = batch_surge_exact(u[changed],
                                        batch_thrust_for_speed(speed_command[changed], part),
                                        dt, part)
    return u_next, SurgeMemo(u, speed_command, u_next)


def _exact_steering(x: BatchState, delta: FloatArray, m: BatchSteering, gain: FloatArray,
                    h: float, substeps: int, start_speed: FloatArray, start: Kinematics | None
                    ) -> tuple[BatchState, Kinematics]:
    """The exact steering step of :mod:`.batch` with the first kinematics at ``start_speed``
    (``start`` if given), and the last kinematics. ``gain`` is
    :attr:`BatchSchedule.steering_gain`: the half and full steps' states come together,
    term by term over its columns, in the order of :func:`.batch._apply`."""
    north, east, psi, v, r = x
    n0, e0 = batch_kinematics(psi, v, m._replace(speed=start_speed)) if start is None else start
    for _ in range(substeps):
        step = gain[0] * v + gain[1] * r + gain[2] * psi + gain[3] * delta  # v_h, v, r, psi_h, psi
        v, r, psi = step[1], step[2], step[4]
        (nh, n1), (eh, e1) = batch_kinematics(step[3:], step[:2], m)  # at half and full step
        north = north + h / 6.0 * (n0 + 4.0 * nh + n1)  # Thesis eq. 17, Simpson's rule
        east = east + h / 6.0 * (e0 + 4.0 * eh + e1)  # Thesis eq. 18, Simpson's rule
        n0, e0 = n1, e1
    return BatchState(north, east, psi, v, r), (n0, e0)

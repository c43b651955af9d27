"""The 3-D plant step: fins, steering, diving and surge, as one pure value-in, value-out law.

Both the in-process 3-D runner (``remus_mission.runner3d``) and the ``remus-dynamics`` node
step a vertical scenario through these two functions, so a lockstep run through the nodes is
the runner's to the bit (docs/vertical-plane.md, "One step", items 5 and 6):

* :func:`apply_fins`: :func:`.fins.fin_step` moves rudder and stern plane from their applied
  angles towards the commands (a fin without lag, rate or limit applies the command itself);
* :func:`advance3d`: the steering stepper and the diving stepper of the surge speed's schedule
  step (:data:`SPEED_STEP` about U_o; at U_o the planar stepper itself), both under the applied
  fins, and the surge under the feed-forward thrust :func:`.surge.thrust_for_speed` of the
  speed command. The horizontal kinematics ignore cos(theta) (decoupled planes, Healey and
  Lienard 1993). The Appendix A integrator has no diving twin: with it the diving model steps by
  explicit Euler.

The steppers are built on first use per speed step and memoised in :class:`Vehicle3D` (each is
a pure function of the step), and :class:`Plant3D` carries which ones it is on, the last
surge result and whether the diving state is its own successor (level flight held), so an
unchanged speed or a held depth costs no work; reruns stay bit-identical.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable, NamedTuple

from .diving import DivingState, diving_linear, make_diving_stepper
from .fins import fin_step
from .integrators import IntegratorName, Stepper, make_stepper
from .model import Current, VehicleState, linear_steering
from .params import FinsParams, VehicleParams
from .surge import make_surge_stepper, speed_schedule, thrust_for_speed

__all__ = ['DivingStepper', 'Plant3D', 'SPEED_STEP', 'Vehicle3D', 'advance3d', 'apply_fins',
           'compile_vehicle3d', 'fin_angles', 'initial_plant3d']

SPEED_STEP = 0.01
"""[m/s] The steppers are scheduled on the surge speed rounded to this step about U_o."""

DivingStepper = Callable[[DivingState, float], DivingState]


@dataclass(frozen=True)
class Vehicle3D:
    """A vehicle compiled for 3-D stepping at ``dt`` [s]: ``steering(u)`` / ``diving(u)`` the
    steppers of u's speed step (memoised), ``surge(u, thrust)`` the exact surge step and
    ``scheduled(u)`` the speed [m/s] the steppers of u are built for."""

    params: VehicleParams
    dt: float
    current: Current
    steering: Callable[[float], Stepper]
    diving: Callable[[float], DivingStepper]
    surge: Callable[[float, float], float]
    scheduled: Callable[[float], float]
    ideal_fins: bool = False
    """Both fins without lag, rate or position limit: :func:`apply_fins` returns the commands."""


class Plant3D(NamedTuple):
    """The plant between steps: the planar state ``x`` and the steering integrator's
    ``memory``, the diving state ``xd``, the surge ``u`` [m/s], the applied fin angles
    ``rudder`` and ``stern`` [rad] (the fins' own state), and the memo: the speed ``on`` whose
    steppers ``steering``/``diving`` are, the last surge's speed ``surged_u`` and command
    ``surged_command`` [m/s] with its result ``u_next``, and ``still``: ``xd`` is, to the bit,
    what ``diving`` makes of itself under ``stern`` (level flight held), so the next step under
    the same stern plane is ``xd`` again."""

    x: VehicleState
    memory: Any
    xd: DivingState
    u: float
    rudder: float
    stern: float
    on: float
    steering: Stepper
    diving: DivingStepper
    surged_u: float
    surged_command: float
    u_next: float
    still: bool


def compile_vehicle3d(p: VehicleParams, dt: float, *, integrator: IntegratorName, substeps: int = 1,
                      current: Current = Current(0.0, 0.0)) -> Vehicle3D:
    """Compile ``p`` (with its ``diving`` and ``surge`` blocks) for 3-D steps of ``dt`` [s]."""
    diving_name: Any = 'euler' if integrator == 'appendix' else integrator
    steering: dict[int, Stepper] = {}
    diving: dict[int, DivingStepper] = {}

    def key(u: float) -> int:
        return round((u - p.speed) / SPEED_STEP)

    def scheduled(u: float) -> float:
        k = key(u)
        return p.speed if k == 0 else p.speed + k * SPEED_STEP

    def steering_at(u: float) -> Stepper:
        k = key(u)
        if k not in steering:
            steering[k] = make_stepper(integrator, linear_steering(speed_schedule(p, scheduled(u))),
                                       dt, substeps=substeps, current=current)
        return steering[k]

    def diving_at(u: float) -> DivingStepper:
        k = key(u)
        if k not in diving:
            diving[k] = make_diving_stepper(diving_name, diving_linear(speed_schedule(p, scheduled(u))),
                                            dt, substeps=substeps)
        return diving[k]

    return Vehicle3D(p, dt, current, steering_at, diving_at, make_surge_stepper('exact', p, dt),
                     scheduled, p.fins.rudder.is_identity and p.fins.stern.is_identity)


def initial_plant3d(v: Vehicle3D, x: VehicleState, xd: DivingState) -> Plant3D:
    """At rest in the fins (both at 0), at the cruise speed U_o."""
    u = v.params.speed
    return Plant3D(x, None, xd, u, 0.0, 0.0, u, v.steering(u), v.diving(u), math.nan, math.nan,
                   u, False)


def apply_fins(v: Vehicle3D, plant: Plant3D, rudder: float, stern: float) -> tuple[float, float]:
    """The rudder and stern plane [rad] the fins apply over the next step, from their applied
    angles in ``plant`` towards the commanded ``rudder`` and ``stern`` [rad]."""
    if v.ideal_fins:  # what fin_angles returns for two identity fins, without asking
        return rudder, stern
    return fin_angles(v.params.fins, v.dt, plant.rudder, plant.stern, rudder, stern)


def fin_angles(fins: FinsParams, dt: float, rudder_applied: float, stern_applied: float,
               rudder: float, stern: float) -> tuple[float, float]:
    """:func:`apply_fins` on plain values: from the applied angles [rad] towards the commands
    [rad] over ``dt`` [s] (a fin without lag, rate or limit applies its command itself)."""
    return (rudder if fins.rudder.is_identity else fin_step(rudder_applied, rudder, dt, fins.rudder),
            stern if fins.stern.is_identity else fin_step(stern_applied, stern, dt, fins.stern))


def advance3d(v: Vehicle3D, plant: Plant3D, rudder: float, stern: float,
              speed_command: float) -> Plant3D:
    """The plant one step on, under the applied ``rudder`` and ``stern`` [rad] (from
    :func:`apply_fins`) and the ``speed_command`` [m/s]."""
    u = plant.u
    steering, diving, on = plant.steering, plant.diving, plant.on
    if u != on:  # the steppers of the speed step u is on (memoised in v)
        steering, diving, on = v.steering(u), v.diving(u), u
    x, memory = steering(plant.x, plant.memory, rudder)
    xd = plant.xd
    held = plant.stern
    if not (plant.still and diving is plant.diving and (stern is held or _same(stern, held))):
        xd, previous = diving(xd, stern), xd  # else: the same inputs, to the bit, as last step
        still = xd == previous and all(_same(a, b) for a, b in zip(xd, previous))
    else:
        still = True
    surged_u, surged_command, u_next = plant.surged_u, plant.surged_command, plant.u_next
    if u != surged_u or speed_command != surged_command:  # the same inputs give the same speed
        surged_u, surged_command = u, speed_command
        u_next = v.surge(u, thrust_for_speed(speed_command, v.params))
    return Plant3D(x, memory, xd, u_next, rudder, stern, on, steering, diving, surged_u,
                   surged_command, u_next, still)


def _same(a: float, b: float) -> bool:
    """``a`` and ``b`` are the same double to the bit (the sign of a zero included; NaN never)."""
    return a == b and (a != 0.0 or math.copysign(1.0, a) == math.copysign(1.0, b))

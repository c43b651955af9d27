"""Fixed-step integrators for :func:`~remus_dynamics.model.state_derivative`.

The rudder is held constant over a step (zero-order hold), as a real servo command is. Every
integrator has the same signature::

    step(x, memory, delta, dt, model, current) -> (x_next, memory_next)

``memory`` is whatever the scheme carries between steps (``None`` for the one-step schemes),
kept as a value so a run can be replayed and compared bit for bit.

* ``rk4`` is the accurate default: classical Runge-Kutta, ``substeps`` per controller step
  (cheap: the controller and sonar run once per step, not per substep).
* ``euler`` is plain explicit Euler.
* ``appendix`` is Appendix A's update, reproduced exactly. The appendix stores the derivative
  computed at step i in column i+1 but integrates with column i, so sway, yaw rate and heading
  advance with the *previous* step's derivative (zero on the first step), while the position
  uses the current heading and sway. That one-step lag is part of the thesis's results.
"""
from __future__ import annotations

from typing import Any, Callable, Literal

from .model import Current, LinearSteering, StateDerivative, VehicleState, state_derivative

__all__ = ['Integrator', 'IntegratorName', 'appendix_step', 'euler_step', 'integrator', 'rk4_step']

IntegratorName = Literal['appendix', 'euler', 'rk4']
Integrator = Callable[[VehicleState, Any, float, float, LinearSteering, Current],
                      tuple[VehicleState, Any]]


def euler_step(x: VehicleState, delta: float, dt: float, m: LinearSteering,
               current: Current = Current()) -> VehicleState:
    """One explicit Euler step of length ``dt`` [s]; every derivative uses the starting state."""
    d = state_derivative(x, delta, m, current)
    return VehicleState(north=x.north + d.north * dt, east=x.east + d.east * dt,
                        psi=x.psi + dt * d.psi, v=x.v + dt * d.v, r=x.r + dt * d.r)


def appendix_step(x: VehicleState, lagged: StateDerivative | None, delta: float, dt: float,
                  m: LinearSteering, current: Current = Current()
                  ) -> tuple[VehicleState, StateDerivative]:
    """Appendix A's update: v, r, psi advance with ``lagged`` (the previous step's derivative).

    Returns the new state and this step's derivative, to be passed as ``lagged`` next time.
    Operation order follows the appendix so the result matches it to the last bit.
    """
    d = state_derivative(x, delta, m, current)
    if lagged is None:
        lagged = StateDerivative(0.0, 0.0, 0.0, 0.0, 0.0)
    return VehicleState(north=x.north + d.north * dt, east=x.east + d.east * dt,
                        psi=x.psi + dt * lagged.psi, v=x.v + dt * lagged.v,
                        r=x.r + dt * lagged.r), d


def rk4_step(x: VehicleState, delta: float, dt: float, m: LinearSteering,
             current: Current = Current(), substeps: int = 1) -> VehicleState:
    """Classical fourth-order Runge-Kutta over ``dt`` [s] in ``substeps`` equal steps."""
    h = dt / substeps
    for _ in range(substeps):
        k1 = state_derivative(x, delta, m, current)
        k2 = state_derivative(_advance(x, k1, 0.5 * h), delta, m, current)
        k3 = state_derivative(_advance(x, k2, 0.5 * h), delta, m, current)
        k4 = state_derivative(_advance(x, k3, h), delta, m, current)
        x = VehicleState(*(xi + h / 6.0 * (a + 2.0 * b + 2.0 * c + d)
                           for xi, a, b, c, d in zip(x, k1, k2, k3, k4)))
    return x


def integrator(name: IntegratorName, substeps: int = 1) -> Integrator:
    """Return the step function called ``name`` in the common signature (module docstring)."""
    if name == 'appendix':
        if substeps != 1:
            raise ValueError('the appendix integrator reproduces Appendix A and takes no substeps')
        return lambda x, mem, d, dt, m, c: appendix_step(x, mem, d, dt, m, c)
    if name == 'euler':
        return lambda x, mem, d, dt, m, c: (_euler_substeps(x, d, dt, m, c, substeps), None)
    if name == 'rk4':
        return lambda x, mem, d, dt, m, c: (rk4_step(x, d, dt, m, c, substeps), None)
    raise ValueError(f"unknown integrator {name!r} (expected 'appendix', 'euler' or 'rk4')")


def _euler_substeps(x: VehicleState, delta: float, dt: float, m: LinearSteering,
                    current: Current, substeps: int) -> VehicleState:
    h = dt / substeps
    for _ in range(substeps):
        x = euler_step(x, delta, h, m, current)
    return x


def _advance(x: VehicleState, d: StateDerivative, h: float) -> VehicleState:
    return VehicleState(*(xi + h * di for xi, di in zip(x, d)))

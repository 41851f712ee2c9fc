"""A step of one actuator alone (thesis §2.2, Figs. 5-8) as a :class:`SimulationResult`."""
from __future__ import annotations

from ..plant.actuators import step_response
from .result import COMPLETED, SimulationResult
from .scenario import ActuatorTest


def fly_actuator(test: ActuatorTest) -> SimulationResult:
    """The limited second-order actuator's response to the step of ``test``.

    Signals ``t, cmd, position, rate`` and the same under the closed-loop names
    (``de, de_dot, de_cmd`` for the elevator, ``dth, dth_dot, dth_cmd`` for the throttle), so
    that the actuator metrics read both kinds of run; ``meta["actuator"]`` names the actuator.
    """
    act = test.model
    r = step_response(act, test.amplitude, t_step=test.t_step, duration=test.duration, dt=test.dt,
                      initial=test.initial)
    sig = dict(r)
    prefix = "de" if test.actuator == "elevator" else "dth"
    sig[prefix], sig[f"{prefix}_dot"], sig[f"{prefix}_cmd"] = r["position"], r["rate"], r["cmd"]
    return SimulationResult(sig, COMPLETED, meta={"actuator": act.name, "scenario": test})

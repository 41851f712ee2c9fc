"""Fly any run object: the closed loop, the chapter-3 inversion harness or an actuator step."""
from __future__ import annotations

from .actuator_test import fly_actuator
from .inversion_test import fly_inversion
from .result import SimulationResult
from .scenario import ActuatorTest, InversionScenario, Scenario
from .simulator import fly


def fly_run(run: Scenario | InversionScenario | ActuatorTest) -> SimulationResult:
    """The :class:`SimulationResult` of ``run`` by :func:`fly`, :func:`fly_inversion` or :func:`fly_actuator`."""
    if isinstance(run, Scenario):
        return fly(run)
    if isinstance(run, InversionScenario):
        return fly_inversion(run)
    if isinstance(run, ActuatorTest):
        return fly_actuator(run)
    raise TypeError(f"not a run object: {type(run).__name__}")

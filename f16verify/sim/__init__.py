"""Simulation: scenarios, command signals, the closed-loop RK4 simulator, the chapter-3 inversion
harness and the named-signal result.

Public API: :class:`Scenario` / :func:`fly` and the convenience :func:`simulate` (closed loop),
:class:`InversionScenario` / :func:`fly_inversion` and the convenience
:func:`f16verify.sim.inversion_test.inversion_test` (chapter 3),
:class:`ActuatorTest` / :func:`fly_actuator`, :func:`fly_run` (any of them), :class:`Command`, :mod:`signals`,
:class:`SimulationResult`.
"""
from . import signals
from .actuator_test import fly_actuator
from .inversion_test import fly_inversion
from .result import SimulationResult
from .scenario import ActuatorTest, Command, InversionScenario, Scenario
from .runs import fly_run
from .simulator import build_scenario, fly, simulate

__all__ = ["signals", "SimulationResult", "Scenario", "InversionScenario", "ActuatorTest", "Command", "fly",
           "fly_inversion", "fly_actuator", "fly_run", "simulate", "build_scenario"]

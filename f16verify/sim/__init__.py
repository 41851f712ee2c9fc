"""Simulation: command signals, the closed-loop RK4 simulator and its named-signal result."""
from . import signals
from .result import SimulationResult
from .simulator import simulate

__all__ = ["signals", "SimulationResult", "simulate"]

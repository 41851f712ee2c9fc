"""The F-16 longitudinal plant of thesis chapter 2 (the "truth" aircraft).

Public API: :class:`F16`, :func:`trim`, :func:`linearise`, :func:`longitudinal_modes`,
the actuators :data:`ELEVATOR`, :data:`THROTTLE`, :func:`atmosphere` and the flight condition
:class:`FlightCondition` (default :data:`A08`, the thesis' trim point).
"""
from ..errors import EnvelopeError, TrimError
from .actuators import ELEVATOR, THROTTLE, Actuator, step_response
from .aircraft import F16, AircraftConstants
from .atmosphere import atmosphere
from .trim import A08, FlightCondition, TrimPoint, linearise, longitudinal_modes, trim

__all__ = ["F16", "AircraftConstants", "trim", "TrimPoint", "FlightCondition", "A08", "linearise", "longitudinal_modes", "atmosphere",
           "ELEVATOR", "THROTTLE", "Actuator", "step_response", "EnvelopeError", "TrimError"]

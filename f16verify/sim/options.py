"""Option checks and the on-board model shared by the closed-loop simulator and the inversion harness."""
from __future__ import annotations

from ..errors import UsageError
from ..fcs import codes as C
from ..plant import aerodynamics as A
from ..plant.aircraft import F16


def check_inversion_options(derivative_mode: str, inversion: str) -> None:
    """Raise a :class:`UsageError` for an unknown derivative mode or inversion method."""
    if derivative_mode not in A.DERIVATIVE_MODES:
        raise UsageError(f"unknown derivative mode {derivative_mode!r}; valid: {', '.join(A.DERIVATIVE_MODES)}")
    if inversion not in C.INVERSION_METHODS:
        raise UsageError(f"unknown inversion method {inversion!r}; valid: {', '.join(C.INVERSION_METHODS)}")
    if inversion == "analytical" and derivative_mode == "smooth":
        raise UsageError("the analytical q-dot inversion solves the multilinear tables; "
                         "use inversion 'allocation' with derivative mode 'smooth'")


def onboard_model(plant: F16 | None, onboard: F16 | None, lift_damping: bool,
                  elevator_acceleration_lift: bool) -> tuple[F16, F16]:
    """(plant, on-board model): the on-board copy defaults to the plant (§4.3) with the options applied."""
    plant = plant or F16()
    onboard = onboard or plant
    if lift_damping:
        onboard = onboard.with_constants(lift_damping=True)
    if not elevator_acceleration_lift:
        onboard = onboard.with_constants(elevator_acceleration_lift=False)
    return plant, onboard

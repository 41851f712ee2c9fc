"""Flight-envelope maps of the real closed loop (beyond the thesis, EXT-10).

Every thesis experiment sits at one trim point (A-08: 150 m/s at 5000 m).  A map repeats the
linearisation of :mod:`.real_loop` over a speed x altitude grid inside the aerodynamic
envelope (Mach 0.1-0.6, 0-20 km) for one loop set and its options, and records per point:

* the trim (alpha, elevator, throttle) -- a condition outside the envelope or without a trim is
  a marked cell with its reason, never an error;
* stability of the real loop (no mode with Re > 1e-5 1/s; neutral modes are not counted) and
  whether it is only slowly unstable (every growing mode doubles slower than 55 s), its least
  damping and the least-stable mode with the states it lives in;
* Γ-compliance: every mode of the real loop lies inside the Γ of the loop it belongs to (by
  participation, :func:`.real_loop.mode_owner`) -- the Γ its gains were designed for: the open
  left half-plane for the thesis gains of Tables 3-11, the stored region of
  ``data/designed_gains.json`` for gamma3 and nz2; modes of no loop (internal dynamics:
  altitude, attitude) only have to be stable;
* the disk margin at the elevator command (loop-at-a-time; the throttle loop closed) and, with
  V1, at the throttle command.

Points are independent: ``jobs`` > 1 spreads grid rows over processes with the same result.
"""
from __future__ import annotations

import math
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field, replace
from typing import Any, Sequence

import numpy as np

from ..errors import EnvelopeError, F16VerifyError, TrimError
from ..fcs.loops import loop as registry_loop
from ..plant.atmosphere import atmosphere
from ..sim.scenario import Scenario
from .real_loop import analyse_real_loop, design_compliance

DEFAULT_SPEEDS = (100.0, 200.0, 11)  # m/s: start, stop, count (the CLI's --speed 100:200:11)
DEFAULT_ALTITUDES = (0.0, 12000.0, 7)  # m (--altitude 0:12000:7)


def design_region(loop_id: str) -> str:
    """The Γ (``gamma_regions`` syntax) the loop's gains were designed for: "imag" for Tables 3-11."""
    spec = registry_loop(loop_id)
    return spec.design.get("gamma_spec", "imag") if spec.has_designed_gains else "imag"


@dataclass
class EnvelopePoint:
    """One grid point of an envelope map (SI units; ``None`` where the cell is empty)."""

    speed: float  # m/s
    altitude: float  # m
    mach: float | None
    trimmed: bool
    reason: str = ""  # why the cell is empty (outside the envelope, no trim, ...)
    stable: bool | None = None
    slowly_unstable: bool | None = None  # unstable only in modes doubling slower than 55 s
    eigenvalues: list = field(default_factory=list)  # [[re, im], ...] every eigenvalue, conjugates included
    least_damping: float | None = None
    max_real: float | None = None  # 1/s, largest real part of the non-neutral modes
    least_stable: dict | None = None
    gamma_compliant: bool | None = None
    gamma_outside: list = field(default_factory=list)  # loops (or "internal") with a mode outside its Γ
    disk_margin: float | None = None  # at the elevator command
    disk_margin_throttle: float | None = None
    trim: dict | None = None
    residual: float | None = None

    def as_dict(self) -> dict[str, Any]:
        return dict(self.__dict__)


@dataclass
class EnvelopeMap:
    """A map: the loop set, its options, the grid and one :class:`EnvelopePoint` per cell."""

    loops: tuple[str, ...]
    options: dict
    speeds: np.ndarray
    altitudes: np.ndarray
    gamma: float
    points: list[EnvelopePoint]  # altitude-major: points[i_alt * len(speeds) + i_speed]
    regions: dict  # loop -> design Γ

    @classmethod
    def of(cls, template: Scenario, speeds, altitudes, points: list, options: dict | None = None) -> "EnvelopeMap":
        """The map of ``template``'s loop set over ``speeds`` x ``altitudes`` with its ``points`` (altitude-major)."""
        return cls(tuple(template.slot_of), dict(options or {}), np.asarray(speeds, float),
                   np.asarray(altitudes, float), template.gamma, points,
                   {lid: design_region(lid) for lid in template.slot_of})

    def grid(self, name: str) -> np.ndarray:
        """The field ``name`` of every point as an (altitudes, speeds) float array (NaN: empty cell)."""
        vals = [getattr(p, name) for p in self.points]
        out = np.array([np.nan if v is None else float(v) for v in vals])
        return out.reshape(len(self.altitudes), len(self.speeds))

    def point(self, speed: float, altitude: float) -> EnvelopePoint:
        return min(self.points, key=lambda p: (p.speed - speed) ** 2 + ((p.altitude - altitude) / 100.0) ** 2)

    def counts(self) -> dict[str, int]:
        trimmed = [p for p in self.points if p.trimmed]
        return {"points": len(self.points), "trimmed": len(trimmed),
                "stable": sum(bool(p.stable) for p in trimmed),
                "slowly_unstable": sum(bool(p.slowly_unstable) for p in trimmed),
                "gamma_compliant": sum(bool(p.gamma_compliant) for p in trimmed)}

    def as_dict(self) -> dict[str, Any]:
        return {"loop": self.loops[0] if self.loops else None, "loops": list(self.loops), "options": self.options,
                "gamma_deg": math.degrees(self.gamma), "regions": self.regions,
                "speeds": [float(v) for v in self.speeds], "altitudes": [float(h) for h in self.altitudes],
                "counts": self.counts(), "points": [p.as_dict() for p in self.points]}


def envelope_point(template: Scenario, speed: float, altitude: float) -> EnvelopePoint:
    """Linearise ``template`` re-trimmed at (``speed`` [m/s], ``altitude`` [m]); an empty cell on failure."""
    return linearised_point(template, speed, altitude)[0]


def linearised_point(template: Scenario, speed: float, altitude: float, *, ideal: bool = False):
    """(:class:`EnvelopePoint`, the :class:`.real_loop.RealLoop` or None for an empty cell); ``ideal``
    adds the ideal-inversion comparison to the real loop (not to the point)."""
    try:
        mach = speed / atmosphere(altitude).speed_of_sound
    except F16VerifyError:
        mach = None
    point = EnvelopePoint(float(speed), float(altitude), mach, False)
    try:
        sc = replace(template, speed=float(speed), altitude=float(altitude), trim_point=None)
        rl = analyse_real_loop(sc, ideal=ideal)
    except EnvelopeError as exc:
        point.reason = f"outside the envelope: {exc}"
        return point, None
    except TrimError as exc:
        point.reason = str(exc)
        return point, None
    except (F16VerifyError, FloatingPointError, np.linalg.LinAlgError) as exc:
        point.reason = f"not linearised: {exc}"
        return point, None
    tp = rl.jac.trim
    point.trimmed = True
    point.trim = {"alpha_deg": math.degrees(tp.alpha), "elevator_deg": math.degrees(tp.elevator),
                  "throttle": tp.throttle}
    point.residual = rl.jac.residual
    point.stable = rl.stable
    point.slowly_unstable = rl.slowly_unstable
    point.eigenvalues = [[z.real, z.imag] for z in rl.eigenvalues]
    point.least_damping = rl.least_damping
    ls = rl.least_stable
    point.max_real = ls.eigenvalue.real
    point.least_stable = ls.as_dict() | {"lives_in": ls.lives_in}
    if "elevator" in rl.margins:
        point.disk_margin = rl.margins["elevator"].disk_margin
    if "throttle" in rl.margins:
        point.disk_margin_throttle = rl.margins["throttle"].disk_margin
    outside = design_compliance(rl, {lid: design_region(lid) for lid in template.slot_of})
    point.gamma_outside = sorted(k or "internal" for k in outside)
    point.gamma_compliant = not outside
    return point, rl


def _row(args) -> list[EnvelopePoint]:
    template, speeds, altitude = args
    from .._jit import ensure_kernels

    ensure_kernels()
    return [envelope_point(template, v, altitude) for v in speeds]


def envelope_map(template: Scenario, speeds: Sequence[float], altitudes: Sequence[float], *,
                 jobs: int = 1, options: dict | None = None) -> EnvelopeMap:
    """The envelope map of the loop set and options of ``template`` over ``speeds`` x ``altitudes``.

    Parameters
    ----------
    template : Scenario
        Loops and options (its speed and altitude are replaced per point, its gamma kept).
    speeds, altitudes : sequence of float
        Grid [m/s], [m].
    jobs : int
        Worker processes (rows of the grid are independent; 1: in this process).
    options : dict, optional
        The options as the user gave them, recorded in the map (``--json``).

    Returns
    -------
    EnvelopeMap

    Examples
    --------
    >>> m = envelope_map(Scenario(loops=("q1", "V1"), duration=1.0), [60.0, 150.0], [5000.0, 19000.0])
    >>> [(p.speed, p.altitude, p.trimmed, p.stable) for p in m.points]  # doctest: +NORMALIZE_WHITESPACE
    [(60.0, 5000.0, True, True), (150.0, 5000.0, True, True), (60.0, 19000.0, False, None),
     (150.0, 19000.0, False, None)]
    >>> m.points[3].reason
    'no trim inside the envelope at V=150 m/s, h=19000 m, gamma=0 deg (throttle at its limit); residual 0.483'

    """
    speeds = np.asarray(speeds, float)
    altitudes = np.asarray(altitudes, float)
    tasks = [(template, speeds, float(h)) for h in altitudes]
    if jobs > 1 and len(tasks) > 1:
        with ProcessPoolExecutor(max_workers=min(jobs, len(tasks))) as pool:
            rows = list(pool.map(_row, tasks))
    else:
        rows = [_row(t) for t in tasks]
    return EnvelopeMap.of(template, speeds, altitudes, [p for row in rows for p in row], options)

"""Verification cases as data (``cases/*.toml``): schema, loading and validation.

A case names the experiment (thesis figures/tables, requirement ids, assumptions), its setup
(one or more *runs*: a closed-loop simulation, a chapter-3 inversion test, an actuator step,
or an analysis procedure) and its checks (metric, comparator, threshold with unit, requirement
id, published reference).  Every problem is reported as one line naming the file, the key and
the problem (:class:`~f16verify.errors.CaseError`).
"""
from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..errors import CaseError, UsageError
from ..fcs.loops import LOOP_IDS
from ..plant import envelope as E
from ..sim import signals as S
from .units import factor

KINDS = ("analysis", "actuator", "inversion", "simulation")
COMMON_SETUP = {"duration": float, "speed": float, "altitude": float, "derivative_mode": str, "lift_damping": bool,
                "plant_surface": str, "elevator_acceleration_lift": bool}
SETUP_KEYS = {
    "simulation": {**COMMON_SETUP, "loops": list, "dt": float, "substeps": int, "gamma_deg": float, "pch": bool,
                   "inversion": str, "rd2_integrator_on": str, "nz1_thesis_denominator": bool, "commands": dict,
                   "gains": dict, "reference_models": dict, "plot": list},
    "inversion": {**COMMON_SETUP, "loop": str, "nu": dict, "sample_time": float, "method": str,
                  "elevator_rate": str},
    "actuator": {"actuator": str, "amplitude": float, "unit": str, "initial": float, "t_step": float,
                 "duration": float, "dt": float, "random_steps": int, "seed": int},
    "analysis": {"procedure": str, "loops": list},
}
TOP_KEYS = {"id": str, "title": str, "kind": str, "purpose": str, "thesis_refs": list, "requirements": list,
            "assumptions": list, "findings": list, "section": str, "setup": dict, "runs": list, "checks": list}
REQUIRED_TOP = ("id", "title", "kind", "purpose", "requirements", "setup", "checks")
REQUIRED_SETUP = {"simulation": ("loops", "duration"), "inversion": ("loop", "nu", "sample_time", "duration"),
                  "actuator": ("amplitude", "duration"), "analysis": ("procedure",)}
CHECK_KEYS = {"requirement": str, "name": str, "metric": str, "run": str, "comparator": str, "threshold": object,
              "unit": str, "reference": object, "expected_deviation": str, "note": str, "params": dict}
SIGNAL_EXTRA = {"unit": str, "relative": bool}


@dataclass
class CheckSpec:
    requirement: str
    name: str
    metric: str
    run: str | None
    comparator: str
    threshold: Any
    unit: str
    reference: Any
    expected_deviation: str | None
    note: str
    params: dict


@dataclass
class Run:
    name: str
    setup: dict  # validated, SI units, signals built


@dataclass
class Case:
    id: str
    title: str
    kind: str
    purpose: str
    path: Path | None
    thesis_refs: list[str]
    requirements: list[str]
    assumptions: list[str]
    findings: list[str]
    section: str
    runs: list[Run]
    checks: list[CheckSpec]
    raw_setup: dict = field(default_factory=dict)


class _Ctx:
    """Where a problem is (file and key path) for one-line messages."""

    def __init__(self, path: Path | str):
        self.path = str(path)

    def error(self, key: str, problem: str) -> CaseError:
        return CaseError(f"{self.path}: {key}: {problem}")


def _typecheck(ctx: _Ctx, key: str, value: Any, typ) -> Any:
    if typ is object:
        return value
    if typ is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ctx.error(key, f"expected a number, got {type(value).__name__} {value!r}")
        if not math.isfinite(value):
            raise ctx.error(key, f"expected a finite number, got {value!r}")
        return float(value)
    if typ is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ctx.error(key, f"expected an integer, got {value!r}")
        return value
    if not isinstance(value, typ):
        raise ctx.error(key, f"expected {typ.__name__}, got {type(value).__name__} {value!r}")
    return value


def _check_keys(ctx: _Ctx, where: str, table: dict, allowed: dict) -> dict:
    out = {}
    for key, value in table.items():
        full = f"{where}.{key}" if where else key
        if key not in allowed:
            raise ctx.error(full, f"unknown key; valid keys: {', '.join(sorted(allowed))}")
        out[key] = _typecheck(ctx, full, value, allowed[key])
    return out


def build_signal(ctx: _Ctx, where: str, table: dict) -> tuple[S.Signal, bool]:
    """A signal from its case-file table (unit conversion to SI/rad); returns (signal, relative)."""
    table = dict(table)
    unit = table.pop("unit", "")
    relative = table.pop("relative", True)
    if not isinstance(relative, bool):
        raise ctx.error(f"{where}.relative", f"expected bool, got {relative!r}")
    k = factor(unit, f"{ctx.path}: {where}.unit: ")
    for key in ("value", "amplitude", "offset", "initial"):
        if key in table:
            table[key] = _typecheck(ctx, f"{where}.{key}", table[key], float) * k
    if "values" in table:
        vals = _typecheck(ctx, f"{where}.values", table["values"], list)
        table["values"] = [_typecheck(ctx, f"{where}.values", v, float) * k for v in vals]
    if "times" in table:
        times = _typecheck(ctx, f"{where}.times", table["times"], list)
        table["times"] = [_typecheck(ctx, f"{where}.times", v, float) for v in times]
    for key in ("f0", "f1", "duration", "start", "frequency", "phase", "angular_frequency"):
        if key in table:
            table[key] = _typecheck(ctx, f"{where}.{key}", table[key], float)
    try:
        return S.from_dict(table), relative
    except (UsageError, TypeError) as exc:
        raise ctx.error(where, str(exc)) from None


def _command_envelope(ctx: _Ctx, where: str, loop_id: str, sig: S.Signal, relative: bool, setup: dict) -> None:
    """Reject commands that would ask for a state outside the aerodynamic envelope (spec 2.7.3)."""
    from ..plant.aircraft import F16
    from ..plant.atmosphere import atmosphere
    from ..plant.trim import trim

    lo, hi = sig.extremes()
    output = {"V1": "V", "alpha1": "alpha", "alpha2": "alpha"}.get(loop_id)
    if output is None:
        return
    base = 0.0
    speed, altitude = setup.get("speed", 150.0), setup.get("altitude", 5000.0)
    if relative:
        if output == "V":
            base = speed
        else:
            try:
                base = trim(F16(), speed, altitude).alpha
            except Exception:  # the trim itself is checked when the case runs
                return
    if output == "alpha":
        a_lo, a_hi = (math.radians(v) for v in E.ALPHA_DEG)
        for v in (base + lo, base + hi):
            if not a_lo <= v <= a_hi:
                raise ctx.error(where, f"commands angle of attack {math.degrees(v):.4g} deg, outside the "
                                       f"aerodynamic envelope [{E.ALPHA_DEG[0]:g}, {E.ALPHA_DEG[1]:g}] deg")
    else:
        a = atmosphere(altitude).speed_of_sound
        for v in (base + lo, base + hi):
            if not E.MACH[0] <= v / a <= E.MACH[1]:
                raise ctx.error(where, f"commands V = {v:.4g} m/s, Mach {v / a:.3f}, outside the aerodynamic "
                                       f"envelope [{E.MACH[0]:g}, {E.MACH[1]:g}]")


def _validate_setup(ctx: _Ctx, kind: str, where: str, setup: dict) -> dict:
    out = _check_keys(ctx, where, setup, SETUP_KEYS[kind])
    for key in REQUIRED_SETUP[kind]:
        if key not in out:
            raise ctx.error(f"{where}.{key}", f"missing required key ({kind} cases need "
                                              f"{', '.join(REQUIRED_SETUP[kind])})")
    if "altitude" in out and not E.ALTITUDE_M[0] <= out["altitude"] <= E.ALTITUDE_M[1]:
        raise ctx.error(f"{where}.altitude", f"{out['altitude']:g} m is outside the envelope [0, 20000] m")
    if kind == "simulation":
        for i, lid in enumerate(out.get("loops", [])):
            if lid not in LOOP_IDS:
                raise ctx.error(f"{where}.loops[{i}]", f"unknown loop {lid!r}; valid loops: {', '.join(LOOP_IDS)}")
        cmds = {}
        for lid, table in out.get("commands", {}).items():
            if lid not in LOOP_IDS:
                raise ctx.error(f"{where}.commands.{lid}", f"unknown loop; valid loops: {', '.join(LOOP_IDS)}")
            if not isinstance(table, dict):
                raise ctx.error(f"{where}.commands.{lid}", "expected a table with 'kind' and parameters")
            sig, rel = build_signal(ctx, f"{where}.commands.{lid}", table)
            _command_envelope(ctx, f"{where}.commands.{lid}", lid, sig, rel, out)
            cmds[lid] = (sig, rel)
        out["commands"] = cmds
        for lid in out.get("gains", {}):
            if lid not in LOOP_IDS:
                raise ctx.error(f"{where}.gains.{lid}", f"unknown loop; valid loops: {', '.join(LOOP_IDS)}")
    elif kind == "inversion":
        if "loop" in out and out["loop"] not in LOOP_IDS:
            raise ctx.error(f"{where}.loop", f"unknown loop {out['loop']!r}; valid loops: {', '.join(LOOP_IDS)}")
        if "nu" in out:
            out["nu"], _ = build_signal(ctx, f"{where}.nu", out["nu"])
    elif kind == "actuator":
        if "actuator" in out and out["actuator"] not in ("elevator", "throttle"):
            raise ctx.error(f"{where}.actuator", "expected 'elevator' or 'throttle'")
        factor(out.get("unit", ""), f"{ctx.path}: {where}.unit: ")
    return out


def _check_threshold(ctx: _Ctx, where: str, comparator: str, threshold: Any) -> None:
    """The threshold a comparator can use: a number (an order), [low, high] (``in``), any scalar (``==``);
    an order may also take its threshold from a value of the case's procedure (``procedure:KEY``)."""
    from .checks import ORDER_COMPARATORS
    from .metrics import is_procedure_value

    def number(v):
        return isinstance(v, (int, float)) and not isinstance(v, bool)

    if threshold is None:
        raise ctx.error(where, f"comparator {comparator!r} needs a threshold")
    if is_procedure_value(threshold) and comparator not in ORDER_COMPARATORS:
        raise ctx.error(where, f"a threshold taken from a procedure value ({threshold!r}) needs one of the "
                               f"comparators {', '.join(ORDER_COMPARATORS)}, not {comparator!r}")
    if comparator == "in":
        if not (isinstance(threshold, list) and len(threshold) == 2 and all(map(number, threshold))
                and threshold[0] <= threshold[1]):
            raise ctx.error(where, f"comparator 'in' needs [low, high] with low <= high, not {threshold!r}")
    elif comparator == "==":
        if not isinstance(threshold, (bool, int, float, str)):
            raise ctx.error(where, f"comparator '==' needs a number, boolean or string, not {threshold!r}")
    elif not (number(threshold) or is_procedure_value(threshold)):
        raise ctx.error(where, f"comparator {comparator!r} needs a number or procedure:KEY, not {threshold!r}")


def _check_procedure_reference(ctx: _Ctx, where: str, kind: str, reference: str) -> None:
    """``procedure:KEY`` names a value of an analysis case's procedure: it needs a key and an analysis case."""
    if reference.partition(":")[2] == "":
        raise ctx.error(where, f"{reference!r} names no value; expected procedure:KEY")
    if kind != "analysis":
        raise ctx.error(where, f"{reference!r}: procedure values exist in analysis cases only, not in a {kind} case")


def _check_expected_deviation(ctx: _Ctx, where: str, text: str) -> None:
    """An expected deviation names the documented thesis inconsistencies (I-xx of spec Sec. 11.2) that explain it."""
    from .checks import inconsistency_ids
    from .requirements import register_inconsistency_ids

    named = inconsistency_ids(text)
    if not named:
        raise ctx.error(where, f"names no documented inconsistency (I-xx, spec Sec. 11.2): {text!r}")
    unknown = sorted(named - register_inconsistency_ids())
    if unknown:
        raise ctx.error(where, f"unknown inconsistency {', '.join(unknown)} (not in the spec register)")


def load_case(path: str | Path) -> Case:
    """Read and validate one case file."""
    path = Path(path)
    ctx = _Ctx(path)
    try:
        raw = tomllib.loads(path.read_text())
    except FileNotFoundError:
        raise CaseError(f"{path}: no such case file") from None
    except tomllib.TOMLDecodeError as exc:
        raise CaseError(f"{path}: malformed TOML: {exc}") from None
    except UnicodeDecodeError as exc:
        raise CaseError(f"{path}: not a UTF-8 text file ({exc.reason} at byte {exc.start})") from None
    except OSError as exc:
        raise CaseError(f"{path}: cannot be read: {exc.strerror or exc}") from None
    return case_from_dict(raw, ctx)


def case_from_dict(raw: dict, ctx: _Ctx | None = None) -> Case:
    ctx = ctx or _Ctx("<case>")
    top = _check_keys(ctx, "", raw, TOP_KEYS)
    for key in REQUIRED_TOP:
        if key not in top:
            raise ctx.error(key, "missing required key")
    kind = top["kind"]
    if kind not in KINDS:
        raise ctx.error("kind", f"unknown kind {kind!r}; valid kinds: {', '.join(KINDS)}")
    from .requirements import requirement_ids

    known = requirement_ids()
    for i, req in enumerate(top["requirements"]):
        if req not in known:
            raise ctx.error(f"requirements[{i}]", f"unknown requirement id {req!r} (spec Sec. 10)")
    base = dict(top["setup"])
    runs = []
    overrides = top.get("runs") or [{"name": "main"}]
    for i, ov in enumerate(overrides):
        if not isinstance(ov, dict) or "name" not in ov:
            raise ctx.error(f"runs[{i}]", "each run needs a 'name'")
        merged = {**base, **{k: v for k, v in ov.items() if k != "name"}}
        if isinstance(base.get("commands"), dict) and isinstance(ov.get("commands"), dict):
            merged["commands"] = {**base["commands"], **ov["commands"]}
        runs.append(Run(str(ov["name"]), _validate_setup(ctx, kind, f"runs[{i}]" if "runs" in top else "setup",
                                                         merged)))
    names = [r.name for r in runs]
    if len(set(names)) != len(names):
        raise ctx.error("runs", "run names must be unique")
    from .metrics import METRICS, is_procedure_value

    checks = []
    for i, c in enumerate(top["checks"]):
        where = f"checks[{i}]"
        if not isinstance(c, dict):
            raise ctx.error(where, "expected a table")
        c = _check_keys(ctx, where, c, CHECK_KEYS)
        for key in ("requirement", "name", "metric"):
            if key not in c:
                raise ctx.error(f"{where}.{key}", "missing required key")
        if c["requirement"] not in known:
            raise ctx.error(f"{where}.requirement", f"unknown requirement id {c['requirement']!r}")
        if c["requirement"] not in top["requirements"]:
            raise ctx.error(f"{where}.requirement", f"{c['requirement']} is not listed in the case's requirements")
        metric = c["metric"]
        if is_procedure_value(metric):
            _check_procedure_reference(ctx, f"{where}.metric", kind, metric)
        elif metric not in METRICS:
            raise ctx.error(f"{where}.metric", f"unknown metric {metric!r}; valid metrics: {', '.join(sorted(METRICS))}")
        if c.get("run") is not None and c["run"] not in names:
            raise ctx.error(f"{where}.run", f"no run named {c['run']!r}; runs: {', '.join(names)}")
        comparator = c.get("comparator", "info")
        from .checks import COMPARATORS

        if comparator not in COMPARATORS:
            raise ctx.error(f"{where}.comparator", f"unknown comparator {comparator!r}; valid: {', '.join(COMPARATORS)}")
        if comparator != "info":
            _check_threshold(ctx, f"{where}.threshold", comparator, c.get("threshold"))
            if is_procedure_value(c["threshold"]):
                _check_procedure_reference(ctx, f"{where}.threshold", kind, c["threshold"])
        if "expected_deviation" in c:
            _check_expected_deviation(ctx, f"{where}.expected_deviation", c["expected_deviation"])
        factor(c.get("unit", ""), f"{ctx.path}: {where}.unit: ")
        checks.append(CheckSpec(c["requirement"], c["name"], metric, c.get("run"), comparator, c.get("threshold"),
                                c.get("unit", ""), c.get("reference"), c.get("expected_deviation"), c.get("note", ""),
                                dict(c.get("params", {}))))
    return Case(top["id"], top["title"], kind, top["purpose"], Path(ctx.path) if ctx.path != "<case>" else None,
                list(top.get("thesis_refs", [])), list(top["requirements"]), list(top.get("assumptions", [])),
                list(top.get("findings", [])), top.get("section", ""), runs, checks, base)


def case_dir() -> Path:
    """The shipped cases: ``cases/`` beside the package in a checkout, else the copy installed
    with the package (``f16verify/_cases``, a link to ``cases/`` in the source tree)."""
    pkg = Path(__file__).resolve().parents[1]
    checkout = pkg.parent / "cases"
    if checkout.is_dir() and (pkg.parent / "pyproject.toml").is_file():
        return checkout
    return pkg / "_cases"


SECTION_ORDER = ("Plant (thesis ch. 2)", "Actuators (thesis §2.2)", "Inversion (thesis ch. 3)",
                 "Stability (thesis §4.2)", "Closed loop (thesis ch. 5)", "Beyond the thesis")


def _order_key(path: Path) -> tuple[int, str]:
    try:
        section = tomllib.loads(path.read_text()).get("section", "")
    except (tomllib.TOMLDecodeError, UnicodeDecodeError):
        section = ""
    rank = SECTION_ORDER.index(section) if section in SECTION_ORDER else len(SECTION_ORDER)
    return rank, path.stem


def discover(folder: Path | None = None) -> list[Path]:
    """The case files of a folder in report order: by section (thesis chapter order), then id."""
    return sorted((folder or case_dir()).glob("*.toml"), key=_order_key)


def resolve(spec: str, folder: Path | None = None) -> Path:
    """A case id or a path to a case file -> the file path."""
    p = Path(spec)
    if p.suffix == ".toml" or p.exists():
        if not p.exists():
            raise CaseError(f"{spec}: no such case file")
        return p
    for f in discover(folder):
        if f.stem == spec:
            return f
    for f in discover(folder):
        try:
            if tomllib.loads(f.read_text()).get("id") == spec:
                return f
        except tomllib.TOMLDecodeError:
            continue
    known = ", ".join(f.stem for f in discover(folder))
    raise CaseError(f"unknown case {spec!r}; known cases: {known}")

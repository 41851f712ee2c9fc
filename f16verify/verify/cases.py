"""Verification cases as data (``cases/*.toml``): schema, loading and validation.

A case names the experiment (thesis figures/tables, requirement ids, assumptions), its setup
(one or more *runs*: a closed-loop simulation, a chapter-3 inversion test, an actuator step,
or an analysis procedure) and its checks (metric, comparator, threshold with unit, requirement
id, published reference).  Every problem is reported as one line naming the file, the key and
the problem (:class:`~f16verify.errors.CaseError`).
"""
from __future__ import annotations

import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..errors import CaseError
from .setups import build_setup
from .toml_schema import Ctx as _Ctx
from .toml_schema import check_keys as _check_keys
from .units import factor

KINDS = ("analysis", "actuator", "inversion", "simulation")
TOP_KEYS = {"id": str, "title": str, "kind": str, "purpose": str, "thesis_refs": list, "requirements": list,
            "assumptions": list, "findings": list, "section": str, "setup": dict, "runs": list, "checks": list,
            "uncertainty": dict}
REQUIRED_TOP = ("id", "title", "kind", "purpose", "requirements", "setup", "checks")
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
    """One run of a case: its name and the validated run object (a
    :class:`~f16verify.sim.scenario.Scenario`, :class:`~f16verify.sim.scenario.InversionScenario`,
    :class:`~f16verify.sim.scenario.ActuatorTest` or :class:`.setups.AnalysisSetup`)."""

    name: str
    scenario: Any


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
    uncertainty: Any = None  # UncertaintySpec of the [uncertainty] table (issue 12), or None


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
        runs.append(Run(str(ov["name"]), build_setup(ctx, kind, f"runs[{i}]" if "runs" in top else "setup", merged)))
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
    uncertainty = None
    if "uncertainty" in top:
        from .uncertainty import parse_uncertainty

        uncertainty = parse_uncertainty(ctx, top["uncertainty"], kind)
    return Case(top["id"], top["title"], kind, top["purpose"], Path(ctx.path) if ctx.path != "<case>" else None,
                list(top.get("thesis_refs", [])), list(top["requirements"]), list(top.get("assumptions", [])),
                list(top.get("findings", [])), top.get("section", ""), runs, checks, uncertainty)


def case_dir() -> Path:
    """The shipped cases: ``cases/`` beside the package in a checkout, else the copy installed
    with the package (``f16verify/_cases``, a link to ``cases/`` in the source tree)."""
    pkg = Path(__file__).resolve().parents[1]
    checkout = pkg.parent / "cases"
    if checkout.is_dir() and (pkg.parent / "pyproject.toml").is_file():
        return checkout
    return pkg / "_cases"


SECTION_ORDER = ("Plant (thesis ch. 2)", "Actuators (thesis §2.2)", "Inversion (thesis ch. 3)",
                 "Stability (thesis §4.2)", "Closed loop (thesis ch. 5)", "Beyond the thesis",
                 "Flight-envelope clearance")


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

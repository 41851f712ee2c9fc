"""The documented FAIL and DEVIATION figures of the chapter-3/5 cases stay what the report explains.

``tests/data/pinned_findings.json`` holds every check value of the cases whose failures are
findings (T3-4, T3-6, T3-7, S5-1, S5-2, S5-3, S5-5, X-LD-NZ1, the smooth-surface variants ...),
recorded from run-all.  The runs are flown again here (without figures) and every value must
agree to 1e-6 relative with the same verdict: a real change of the plant, the laws, the
controller or the integrator moves these numbers by far more.
"""
import json
import math
from pathlib import Path

import pytest

from f16verify.sim import fly_run
from f16verify.verify.cases import case_dir, load_case
from f16verify.verify.checks import judge
from f16verify.verify.metrics import RunContext, compute
from f16verify.verify.units import UNITS

PINNED = json.loads((Path(__file__).parent / "data" / "pinned_findings.json").read_text())["cases"]


def _close(a, b):
    if isinstance(a, list):
        return len(a) == len(b) and all(_close(x, y) for x, y in zip(a, b))
    if isinstance(a, bool) or a is None or b is None:
        return a == b
    if not (math.isfinite(a) and math.isfinite(b)):
        return a == b
    return a == pytest.approx(b, rel=1e-6, abs=1e-12)


@pytest.mark.parametrize("case_id", sorted(PINNED))
def test_documented_figures(case_id):
    case = load_case(case_dir() / f"{case_id}.toml")
    ctx = RunContext({run.name: fly_run(run.scenario) for run in case.runs})
    pinned = {(p["requirement"], p["name"]): p for p in PINNED[case_id]}
    assert len(pinned) == len(case.checks)
    for spec in case.checks:
        raw = compute(ctx, spec.metric, spec.run, spec.params)
        f = UNITS[spec.unit]
        value = [v / f for v in raw] if isinstance(raw, list) else (raw if isinstance(raw, bool) else raw / f)
        want = pinned[(spec.requirement, spec.name)]
        assert _close(value, want["value"]), (spec.name, value, want["value"])
        verdict = judge(spec.requirement, spec.name, value, spec.comparator, spec.threshold,
                        expected_deviation=spec.expected_deviation).verdict
        assert verdict == want["verdict"], spec.name

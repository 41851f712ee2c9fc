"""Verdict aggregation rules (case, requirement, summary)."""
from __future__ import annotations

import pytest

from f16verify.schema import DEVIATION, FAIL, INFO, NOT_TESTED, PASS
from f16verify.verify.aggregate import case_verdict, requirement_table, status_fails, summary, worst
from f16verify.verify.checks import Check


def chk(req, verdict, name="c"):
    return Check(req, name, 1.0, "info" if verdict == INFO else "<", 2.0, verdict=verdict).to_dict()


def case(cid, checks, status="completed", requirements=()):
    return {"id": cid, "checks": checks, "status": status, "requirements": list(requirements)}


@pytest.mark.parametrize("verdicts, expected", [
    ([PASS, FAIL, DEVIATION, INFO], FAIL),
    ([PASS, DEVIATION, INFO], DEVIATION),
    ([PASS, INFO], PASS),
    ([INFO, INFO], INFO),
    ([], INFO),
])
def test_case_verdict_from_checks(verdicts, expected):
    assert case_verdict([chk("REQ-X", v) for v in verdicts]) == expected


def test_case_verdict_accepts_check_objects():
    assert case_verdict([Check("REQ-X", "c", 1, "<", 0, verdict=FAIL)]) == FAIL


def test_case_status_rules():
    assert case_verdict([chk("REQ-X", PASS)], "error") == FAIL
    assert case_verdict([], "stopped") == FAIL
    assert case_verdict([chk("REQ-X", PASS)], "stopped") == PASS
    assert status_fails("error", 3) and status_fails("stopped", 0)
    assert not status_fails("stopped", 1) and not status_fails("completed", 0)
    with pytest.raises(ValueError):
        case_verdict([], "crashed")
    with pytest.raises(ValueError):
        case_verdict([{"name": "c", "verdict": "MAYBE"}])


def test_worst_order():
    assert worst([INFO, PASS]) == PASS and worst([DEVIATION, PASS]) == DEVIATION and worst([]) is None


def test_requirement_table_worst_over_cases_and_not_tested():
    reqs = [{"id": "REQ-A", "group": "g", "claim": "a", "source": "s"},
            {"id": "REQ-B", "group": "g", "claim": "b", "source": "s"},
            {"id": "REQ-C", "group": "g", "claim": "c", "source": "s"}]
    cases = [case("C1", [chk("REQ-A", PASS), chk("REQ-A", INFO)], requirements=["REQ-A", "REQ-C"]),
             case("C2", [chk("REQ-A", DEVIATION), chk("REQ-B", INFO)]),
             case("C3", [chk("REQ-Z", FAIL)])]
    rows = {r["id"]: r for r in requirement_table(cases, reqs)}
    assert rows["REQ-A"]["verdict"] == DEVIATION and rows["REQ-A"]["cases"] == ["C1", "C2"]
    assert rows["REQ-A"]["checks"] == 3
    assert rows["REQ-B"]["verdict"] == INFO
    assert rows["REQ-C"]["verdict"] == NOT_TESTED and rows["REQ-C"]["cases"] == []
    assert rows["REQ-C"]["declared_in"] == ["C1"]
    # an id the register does not know is kept, at the end
    assert list(rows)[-1] == "REQ-Z" and rows["REQ-Z"]["verdict"] == FAIL


def test_summary_counts_and_overall_verdict():
    ok = [case("C1", [chk("REQ-A", PASS), chk("REQ-A", DEVIATION)]), case("C2", [chk("REQ-B", INFO)])]
    s = summary(ok)
    assert s == {"cases": 2, "checks": 3, PASS: 1, FAIL: 0, DEVIATION: 1, INFO: 1, "verdict": PASS}
    assert summary(ok + [case("C3", [], status="error")])["verdict"] == FAIL
    assert summary(ok + [case("C4", [chk("REQ-A", FAIL)])])["verdict"] == FAIL

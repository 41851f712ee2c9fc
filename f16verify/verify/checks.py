"""Check records and verdicts (spec Sec. 10).

A :class:`Check` compares one computed value with a threshold (and, where the thesis
prints one, the published reference value) and carries a verdict:

* ``PASS`` / ``FAIL`` — the comparison holds / does not hold;
* ``DEVIATION`` — the comparison fails for a known, documented thesis inconsistency
  (spec Sec. 11.2, ``I-xx``); the explanation says which one;
* ``INFO`` — a reported value without a pass/fail claim.

Only ``FAIL`` counts as a failed check (``passed`` is False only for FAIL).
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from typing import Any

from ..schema import DEVIATION, FAIL, INFO, PASS

COMPARATORS = ("<", "<=", ">", ">=", "==", "in", "info")


def compare(value: float, comparator: str, threshold: Any) -> bool:
    """Evaluate ``value <comparator> threshold``; ``in`` takes a [low, high] pair."""
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return False
    if comparator == "<":
        return value < threshold
    if comparator == "<=":
        return value <= threshold
    if comparator == ">":
        return value > threshold
    if comparator == ">=":
        return value >= threshold
    if comparator == "==":
        return value == threshold
    if comparator == "in":
        lo, hi = threshold
        return lo <= value <= hi
    raise ValueError(f"unknown comparator {comparator!r}")


@dataclass
class Check:
    requirement: str  # e.g. "REQ-NDI-02"
    name: str  # short description of what is checked
    value: Any  # computed value (float, bool, str) — never a hard-coded result
    comparator: str = "info"  # one of COMPARATORS
    threshold: Any = None
    unit: str = ""
    reference: Any = None  # published value, where the thesis prints one
    verdict: str = INFO
    explanation: str = ""  # why (for DEVIATION: which I-xx and how)
    details: dict = field(default_factory=dict)

    @property
    def passed(self) -> bool:
        return self.verdict != FAIL

    def to_dict(self) -> dict:
        d = asdict(self)
        d["passed"] = self.passed
        return d


def judge(requirement: str, name: str, value: Any, comparator: str, threshold: Any, *, unit: str = "",
          reference: Any = None, expected_deviation: str | None = None, explanation: str = "",
          details: dict | None = None) -> Check:
    """Build a check and its verdict.

    ``expected_deviation`` names a documented thesis inconsistency: a failed comparison
    then becomes ``DEVIATION`` with that explanation; a comparison that unexpectedly
    holds stays ``PASS`` (and says so).
    """
    if comparator == "info":
        return Check(requirement, name, value, comparator, threshold, unit, reference, INFO, explanation,
                     details or {})
    ok = compare(value, comparator, threshold)
    if ok:
        verdict = PASS
        if expected_deviation:
            explanation = (explanation + " " if explanation else "") + \
                f"(a deviation was expected from {expected_deviation}, but the comparison holds)"
    elif expected_deviation:
        verdict = DEVIATION
        explanation = (explanation + " " if explanation else "") + expected_deviation
    else:
        verdict = FAIL
    return Check(requirement, name, value, comparator, threshold, unit, reference, verdict, explanation,
                 details or {})

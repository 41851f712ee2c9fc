"""The documented thesis inconsistencies of the linear analysis (spec Sec. 10.5, 11.2).

Which published table entry the spec says cannot be reproduced (the texts are those of the
spec register, ``data/spec_register.json``).  Data that labels the rows of a pole table, not a verdict: the verification attributes each disagreement it
finds to one of these (or to none), and a case file says which ones it expects.

Keys of :data:`EXPECTED_DEVIATIONS`: (loop, situation, variant, "zeros" | "poles").
"""
from __future__ import annotations

from ..registers import inconsistencies

#: the table entries a documented inconsistency explains -> its id
EXPECTED_DEVIATIONS: dict[tuple[str, str, str, str], str] = {
    ("q1", "no_pch", "as_published", "zeros"): "I-01",
    ("theta1", "no_pch", "as_published", "zeros"): "I-01",
    ("theta1", "next_inner_rm", "as_published", "zeros"): "I-01",
    ("alpha2", "no_pch", "as_published", "zeros"): "I-02",
    ("gamma1", "next_inner_rm", "corrected", "poles"): "I-03",
    ("gamma2", "next_inner_rm", "corrected", "poles"): "I-04",
    ("nz1", "no_pch", "as_published", "poles"): "I-06",
    ("nz1", "next_inner_rm", "as_published", "poles"): "I-06",
}

#: (loop, situation) whose physically consistent model is expected to be unstable -> the id explaining it
EXPECTED_UNSTABLE: dict[tuple[str, str], str] = {
    ("gamma1", "next_inner_rm"): "I-03",
    ("gamma2", "next_inner_rm"): "I-04",
}


def statement(inconsistency: str) -> str:
    """The text of a documented inconsistency as the spec register states it, ``"I-xx: where: finding"``."""
    entry = next(i for i in inconsistencies() if i["id"] == inconsistency)
    return f"{inconsistency}: {entry['where']}: {entry['finding']}"


def explaining(loop_id: str, situation: str, variant: str, kind: str) -> str | None:
    """The id of the inconsistency that explains a disagreement of this table entry, or None."""
    return EXPECTED_DEVIATIONS.get((loop_id, situation, variant, kind))

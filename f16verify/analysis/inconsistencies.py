"""The documented thesis inconsistencies of the linear analysis (spec Sec. 10.5, 11.2).

Which published table entry the spec says cannot be reproduced, and why.  Data that labels
the rows of a pole table, not a verdict: the verification attributes each disagreement it
finds to one of these (or to none), and a case file says which ones it expects.

Keys of :data:`EXPECTED_DEVIATIONS`: (loop, situation, variant, "zeros" | "poles").
"""
from __future__ import annotations

STATEMENTS: dict[str, str] = {
    "I-01": "the printed zeros -39.06, -0.21 repeat poles; s^2 + 5 s + 1 has the zeros -4.79, -0.21",
    "I-02": "printed zero -28.33 is a typo; s^2 + 30 s + 50 gives -28.23",
    "I-03": ("Table 9 next_inner_rm is reproduced only with the alpha2 RM 1/(s^2+8s+16) without its a0; "
             "with the unit-DC-gain RM the loop is unstable"),
    "I-04": ("Table 10 next_inner_rm is reproduced only with the alpha2 RM without a0 (the text names q1); "
             "unit-DC-gain alpha2 RM: unstable; q1 RM: stable, other poles"),
    "I-06": "Table 11 no_pch/next_inner_rm poles are those of Kp = 3 (zeros and PCH poles match the printed Kp = 1.5)",
}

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
    """The full text of a documented inconsistency, ``"I-xx: ..."``."""
    return f"{inconsistency}: {STATEMENTS[inconsistency]}"


def expected(loop_id: str, situation: str, variant: str, kind: str) -> str | None:
    """The statement of the inconsistency that explains a disagreement of this table entry, or None."""
    inconsistency = EXPECTED_DEVIATIONS.get((loop_id, situation, variant, kind))
    return None if inconsistency is None else statement(inconsistency)

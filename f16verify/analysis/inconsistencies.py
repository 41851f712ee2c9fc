"""The documented thesis inconsistencies of the linear analysis (spec Sec. 10.5, 11.2).

These are the *expected* deviations: which table entry the spec says cannot be reproduced
and why.  They only label a disagreement that the computation finds (``judge(...,
expected_deviation=...)``); a computed agreement stays PASS, and a disagreement that is not
listed here is a FAIL.

Keys: (loop, situation, variant, "zeros" | "poles").
"""
from __future__ import annotations

I01 = "I-01: the printed zeros -39.06, -0.21 repeat poles; s^2 + 5 s + 1 has the zeros -4.79, -0.21"
I02 = "I-02: printed zero -28.33 is a typo; s^2 + 30 s + 50 gives -28.23"
I03 = ("I-03: Table 9 next_inner_rm is reproduced only with the alpha2 RM 1/(s^2+8s+16) without its a0; "
       "with the unit-DC-gain RM the loop is unstable")
I04 = ("I-04: Table 10 next_inner_rm is reproduced only with the alpha2 RM without a0 (the text names q1); "
       "unit-DC-gain alpha2 RM: unstable; q1 RM: stable, other poles")
I06 = "I-06: Table 11 no_pch/next_inner_rm poles are those of Kp = 3 (zeros and PCH poles match the printed Kp = 1.5)"

EXPECTED_DEVIATIONS: dict[tuple[str, str, str, str], str] = {
    ("q1", "no_pch", "as_published", "zeros"): I01,
    ("theta1", "no_pch", "as_published", "zeros"): I01,
    ("theta1", "next_inner_rm", "as_published", "zeros"): I01,
    ("alpha2", "no_pch", "as_published", "zeros"): I02,
    ("gamma1", "next_inner_rm", "corrected", "poles"): I03,
    ("gamma2", "next_inner_rm", "corrected", "poles"): I04,
    ("nz1", "no_pch", "as_published", "poles"): I06,
    ("nz1", "next_inner_rm", "as_published", "poles"): I06,
}

#: loops/situations whose physically consistent model is expected to be unstable (REQ-STAB-02)
EXPECTED_UNSTABLE: dict[tuple[str, str], str] = {
    ("gamma1", "next_inner_rm"): I03,
    ("gamma2", "next_inner_rm"): I04,
}


def expected(loop_id: str, situation: str, variant: str, kind: str) -> str | None:
    return EXPECTED_DEVIATIONS.get((loop_id, situation, variant, kind))

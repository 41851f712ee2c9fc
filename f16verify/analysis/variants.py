"""Which situations and structural variants are analysed per loop (spec Sec. 6.5-6.8, 11.2).

Situations (§4.2): ``no_pch`` (PCH neglected, inner loop ideal: (4.25), (4.37), (4.43)),
``next_inner_rm`` (cascaded loops theta1, alpha1, gamma1, gamma2, nz1: the inner loop's
reference model in series, (4.34)) and ``pch`` ((4.29), (4.40), (4.44); the inner loop is
ignored as in the thesis, I-20).

Variants -- where the structure that reproduces a table and the physically consistent one
differ, both are computed:

* ``as_published``: the structure the thesis analysed -- RD-2 integrator on e' (4.35)/(4.37),
  R-15; the inner RM as the tables were computed (for gamma1/gamma2 the alpha2 RM
  1/(s^2 + 8 s + 16) without its a0 numerator, I-03/I-04).
* ``corrected``:
  - RD-2 loops, ``no_pch`` and ``pch``: integrator on e as Fig. 40 draws it (I-07) -- a real
    integral action on the tracking error;
  - gamma1, gamma2 ``next_inner_rm``: the alpha2 RM with unit DC gain 16/(s^2 + 8 s + 16)
    (I-03, I-04), RD-2 integrator as published so that only the inner-RM difference shows;
  - gamma2 ``next_inner_rm`` additionally: the inner loop named by the text of §3.2.8/§4.2.9
    and flown by the simulation, q1 with 1/(0.18 s + 1) (R-25, I-04).

Loops with one structure (RD-1 loops without a gamma inner loop, RD-3) report
``as_published`` only.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping, Sequence

from ..fcs.loops import loop as _loop
from ..plant.actuators import Actuator
from .linear_models import InnerReferenceModel, LinearModel, build_model


@dataclass(frozen=True)
class Variant:
    situation: str
    variant: str  # "as_published" | "corrected"
    model: LinearModel
    structure: str  # human-readable: what makes this variant what it is

    @property
    def inner_description(self) -> str | None:
        return None if self.model.inner is None else self.model.inner.describe()


def inner_reference_model(inner_id: str, unit_dc_gain: bool) -> InnerReferenceModel:
    """The registry's reference model of loop ``inner_id`` as an inner-loop block (4.34)."""
    return InnerReferenceModel(inner_id, _loop(inner_id).reference_model.coefficients, unit_dc_gain)


def inner_options(loop_id: str) -> list[tuple[str, InnerReferenceModel, str]]:
    """(variant, inner RM, structure text) of the next_inner_rm situation."""
    inner = _loop(loop_id).inner
    if inner is None:
        return []
    if loop_id == "gamma1":  # inner loop alpha2 (§3.2.7)
        return [("as_published", inner_reference_model("alpha2", False),
                 "inner alpha2 RM without a0 numerator (reproduces Table 9, I-03)"),
                ("corrected", inner_reference_model("alpha2", True), "inner alpha2 RM with unit DC gain (I-03)")]
    if loop_id == "gamma2":  # tables: alpha2 RM (I-04); text and simulation: q1
        return [("as_published", inner_reference_model("alpha2", False),
                 "inner alpha2 RM without a0 numerator (reproduces Table 10, I-04)"),
                ("corrected", inner_reference_model("alpha2", True), "inner alpha2 RM with unit DC gain (I-04)"),
                ("corrected", inner_reference_model("q1", True),
                 "inner loop q1 as named by the text and flown by the simulation (R-25, I-04)")]
    return [("as_published", inner_reference_model(inner, True), f"inner {inner} RM (unit DC gain)")]


def loop_variants(loop_id: str, *, gains: Mapping[str, float] | None = None,
                  rm_coefficients: Sequence[float] | None = None, actuator: Actuator | None = None
                  ) -> list[Variant]:
    """All analysed (situation, variant) models of ``loop_id`` in table order."""
    spec = _loop(loop_id)
    rd2 = spec.relative_degree == 2
    kw = dict(gains=gains, rm_coefficients=rm_coefficients, actuator=actuator)
    integ = {"de": "RD-2 integrator on e' (4.35), R-15", "e": "RD-2 integrator on e (Fig. 40), I-07"}
    out = [Variant("no_pch", "as_published", build_model(loop_id, "no_pch", **kw),
                   integ["de"] if rd2 else f"RD-{spec.relative_degree} controller as analysed")]
    if rd2:
        out.append(Variant("no_pch", "corrected", build_model(loop_id, "no_pch", rd2_integrator_on="e", **kw),
                           integ["e"]))
    for variant, inner, text in inner_options(loop_id):
        out.append(Variant("next_inner_rm", variant, build_model(loop_id, "next_inner_rm", inner=inner, **kw),
                           text + ("; " + integ["de"] if rd2 else "")))
    out.append(Variant("pch", "as_published", build_model(loop_id, "pch", **kw),
                       "PCH, inner loop ignored (I-20)" + ("; " + integ["de"] if rd2 else "")))
    if rd2:
        out.append(Variant("pch", "corrected", build_model(loop_id, "pch", rd2_integrator_on="e", **kw),
                           "PCH; " + integ["e"]))
    return out

"""Searching for the cause of a disagreement between a computed and a printed table entry.

Three kinds of evidence are looked for, each computed, none assumed:

* a printed zero that coincides with a computed pole of the same situation (a value copied
  from the pole column -- spec I-01);
* a printed value that differs from the computed one, rounded to the printed decimals, in a
  single digit or by two swapped digits (a misprint -- spec I-02);
* a single gain that, changed from its printed value, reproduces all printed poles of the
  situation (spec I-06): every gain is scanned over 1/20 .. 20 times its printed value, the
  best fit is refined, rounded to two significant digits and recomputed with the full
  block model; only an agreeing recomputation is reported.

Nothing found here changes a verdict; it becomes part of the explanation.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .linear_models import LinearModel, zeros_poles
from .pole_tables import Comparison, compare, fmt, fmt_printed, tolerance


def misprint(published: float, computed: float, unit: float) -> str | None:
    """Single-digit difference or swapped adjacent digits at the printed precision."""
    decimals = max(0, round(-np.log10(unit)))
    pub, calc = f"{published:.{decimals}f}", f"{computed:.{decimals}f}"
    if pub == calc or len(pub) != len(calc):
        return None
    diff = [i for i, (a, b) in enumerate(zip(pub, calc)) if a != b]
    single = len(diff) == 1 and pub[diff[0]].isdigit()
    swap = len(diff) == 2 and diff[1] == diff[0] + 1 and pub[diff[0]] == calc[diff[1]] and pub[diff[1]] == calc[diff[0]]
    if single or swap:
        return (f"printed {pub}, computed {calc} ({computed:.4f}): "
                f"{'one digit differs' if single else 'two digits swapped'} -- probable misprint")
    return None


def pair_causes(cmp: Comparison, computed_poles: np.ndarray) -> tuple[list[str], bool]:
    """Explanations for the failed pairs of ``cmp``; the flag says whether all are explained.

    A misprint is only claimed when it is the single disagreeing value of the list.
    """
    notes, explained = [], True
    lone = len(cmp.failed) == 1 and not cmp.unmatched_published and not cmp.unmatched_computed
    for pair in cmp.failed:
        found = None
        pub = fmt_printed(pair.published, pair.unit)
        if cmp.kind == "zeros" and len(computed_poles):
            d = np.abs(computed_poles - pair.published)
            i = int(np.argmin(d))
            if d[i] <= tolerance(pair.published):
                found = (f"printed zero {pub} duplicates the computed pole {fmt(computed_poles[i])}; "
                         f"the computed zero is {fmt(pair.computed)}")
        if found is None and lone and pair.unit is not None:
            parts = [misprint(pair.published.real, pair.computed.real, pair.unit.real)]
            if pair.published.imag != 0:
                parts.append(misprint(pair.published.imag, pair.computed.imag, pair.unit.imag))
            found = next((p for p in parts if p), None)
        if found is None:
            explained = False
            found = f"printed {pub} vs computed {fmt(pair.computed, 4)} (|error| {pair.error:.3g})"
        notes.append(f"{cmp.kind}: {found}")
    if cmp.unmatched_published or cmp.unmatched_computed:
        explained = False
        notes.append(f"{cmp.kind}: {len(cmp.computed)} computed vs {len(cmp.published)} printed")
    return notes, explained


@dataclass
class GainFit:
    gain: str
    printed: float
    fitted: float
    value: float  # the fitted value rounded to two significant digits
    max_abs_error: float  # of the recomputation with ``value``

    def text(self, others: dict[str, float]) -> str:
        rest = ", ".join(f"{k} = {v:g}" for k, v in others.items() if k != self.gain)
        return (f"the printed poles are those of {self.gain} = {self.value:g} (printed {self.printed:g}"
                f"{'; ' + rest + ' as printed' if rest else ''}): recomputed with {self.gain} = {self.value:g} "
                f"they agree (max |error| {self.max_abs_error:.3f}; best fit {self.gain} = {self.fitted:.4g})")


def _fit_cost(poles: np.ndarray, published: np.ndarray) -> float:
    if len(poles) != len(published):
        return np.inf
    c = compare(poles, published, "poles")
    return float(sum(p.error for p in c.pairs))


def _pole_function(model: LinearModel, name: str, g0: float):
    """Poles as a function of one gain: the closed-loop denominator is affine in a gain."""
    def direct(g):
        return zeros_poles(model.with_gains(**{name: g}))[1]

    h = max(1.0, abs(g0)) * 0.5
    dens = [np.real(np.poly(direct(g))) for g in (g0, g0 + h, g0 - 0.6 * h)]
    if len({len(d) for d in dens}) == 1:
        slope = (dens[1] - dens[0]) / h
        if np.allclose(dens[0] - 0.6 * h * slope, dens[2], rtol=1e-7, atol=1e-9 * np.max(np.abs(dens[0]))):
            return lambda g: np.roots(dens[0] + (g - g0) * slope)
    return direct


def gain_fit(model: LinearModel, published_poles: np.ndarray, units: np.ndarray | None = None) -> GainFit | None:
    """A single gain that reproduces all printed poles of ``model``'s situation, or None.

    None as well when the printed gains already reproduce them.

    ``units``: last printed digits (:func:`.pole_tables.printed_units`) for the final check.
    """
    from scipy.optimize import minimize_scalar

    if compare(zeros_poles(model)[1], published_poles, "poles", units).agrees:
        return None  # the printed gains reproduce the printed poles: nothing to explain
    best = None
    for name, g0 in model.gains:
        if g0 == 0.0:
            continue
        poles_of = _pole_function(model, name, g0)
        grid = g0 * np.geomspace(1 / 20, 20, 241)
        cost = np.array([_fit_cost(poles_of(g), published_poles) for g in grid])
        if not np.any(np.isfinite(cost)):
            continue
        i = int(np.argmin(cost))
        lo, hi = sorted((grid[max(i - 1, 0)], grid[min(i + 1, len(grid) - 1)]))
        res = minimize_scalar(lambda g: _fit_cost(poles_of(g), published_poles), bounds=(lo, hi), method="bounded",
                              options={"xatol": 1e-6 * abs(g0)})
        fitted = float(res.x)
        value = float(f"{fitted:.2g}")
        if value == g0 or abs(fitted - g0) <= 1e-3 * abs(g0):
            continue  # the printed value itself is the best fit: no other gain explains anything
        check = compare(zeros_poles(model.with_gains(**{name: value}))[1], published_poles, "poles", units)
        if not check.agrees:
            value = float(f"{fitted:.3g}")
            check = compare(zeros_poles(model.with_gains(**{name: value}))[1], published_poles, "poles", units)
        if check.agrees and (best is None or check.max_abs_error < best.max_abs_error):
            best = GainFit(name, g0, fitted, value, check.max_abs_error)
    return best

"""Verdicts of the linear-analysis requirements (spec Sec. 10.4, 10.5).

REQ-PSA-01..05 (parameter space approach), REQ-TAB-03..11 (one per table), REQ-TAB-12..15,
REQ-STAB-01..04.  Every value is computed here; the documented thesis inconsistencies
(:mod:`.inconsistencies`) only turn an expected failed comparison into a DEVIATION.
"""
from __future__ import annotations

from collections.abc import Iterable
from functools import lru_cache, partial

import numpy as np

from ..fcs.loops import all_loops, loop as _loop
from ..verify.checks import Check, judge
from .inconsistencies import EXPECTED_DEVIATIONS, EXPECTED_UNSTABLE
from .linear_models import zeros_poles
from .pole_tables import as_complex, compare, fmt_list
from .variants import loop_variants

PUBLISHED = tuple(s.id for s in all_loops() if s.has_published_gains)  # not the designed gamma3/nz2
RD1 = tuple(i for i in PUBLISHED if _loop(i).relative_degree == 1)
RD2 = tuple(i for i in PUBLISHED if _loop(i).relative_degree == 2)


@lru_cache(maxsize=None)
def loop_analysis(loop_id: str) -> dict:
    """``analyse_loop(loop_id, region=False)``, computed once per process (do not modify it)."""
    from .api import analyse_loop

    return analyse_loop(loop_id, region=False)


@lru_cache(maxsize=None)
def loop_region_map(loop_id: str, boundary: str = "imag"):
    """``loop_region(loop_id, boundary)`` with the default plane, computed once per process."""
    from .loop_regions import loop_region

    return loop_region(loop_id, boundary)


def crb_quadratic(region) -> np.ndarray:
    """Least-squares K_I = c2 K_P^2 + c1 K_P + c0 through the active CRB points."""
    pts = np.vstack([c.points[c.active] for c in region.curves if c.kind == "crb" and np.any(c.active)])
    return np.polyfit(pts[:, 0], pts[:, 1], 2)


# ----------------------------------------------------------------------------- REQ-PSA
def _psa01() -> Check:
    c2, c1, c0 = crb_quadratic(loop_region_map("q1"))
    v = loop_region_map("V1")
    e2, e1, e0 = crb_quadratic(v)
    err = float(max(abs(c2 - (-0.1736)), abs(c1 - 8.333)))
    return judge("REQ-PSA-01", "q1 CRB (4.31)-(4.32) is K_I = -0.1736 K_P^2 + 8.333 K_P", round(err, 6), "<=", 1e-3,
                 reference="-0.1736, 8.333",
                 explanation=(f"fit through the mapped CRB: K_I = {c2:.5f} K_P^2 + {c1:.4f} K_P + {c0:.1e}; "
                              f"general form w0/(2 zeta) = {20 / 2.4:.4f}, 1/(4 zeta^2) = {1 / 5.76:.5f}; engine (V1): "
                              f"K_I = {e2:.4f} K_P^2 + {e1:.4f} K_P"),
                 details={"q1": [float(c2), float(c1), float(c0)], "V1": [float(e2), float(e1), float(e0)]})


def _psa02() -> Check:
    d = loop_region_map("q1").to_dict()
    rrb = [r for r in d["rrb"] if r["active"]]
    ki_line = [r for r in rrb if abs(r["coefficients"][0]) < 1e-9 and abs(r["coefficients"][1]) < 1e-9]
    ok = bool(ki_line) and ki_line[0]["admissible_side"] == "+" and not d["irb"]
    side = ki_line[0]["admissible_side"] if ki_line else None
    return judge("REQ-PSA-02", "q1: RRB K_I = 0 (admissible side K_I > 0), no IRB", ok, "==", True,
                 explanation=f"RRB lines {[r['coefficients'] for r in d['rrb']]} (c0 + c1 K_P + c2 K_I = 0), "
                             f"admissible side {side}; IRB: {'none' if not d['irb'] else d['irb']} "
                             "(a_4 = 0.0025 does not depend on the gains)")


def _psa03() -> Check:
    details, worst, parts = {}, np.inf, []
    for lid in RD1:
        reg = loop_region_map(lid)
        c2, c1, c0 = crb_quadratic(reg)
        kp, ki = reg.design_point
        bound = float(c2 * kp**2 + c1 * kp + c0)
        signed = float(reg.margin if reg.inside else -reg.margin)
        worst = min(worst, signed)
        details[lid] = {"design": [float(kp), float(ki)], "crb_ki_at_design_kp": bound, "inside": bool(reg.inside),
                        "margin": float(reg.margin)}
        parts.append(f"{lid}: {ki:g} < {bound:.2f}{'' if reg.inside else ' (NOT inside)'}")
    return judge("REQ-PSA-03", "published RD-1 gains strictly inside their Γ-region (imaginary axis)", round(worst, 6),
                 ">", 0.0, explanation="K_I against the CRB bound at the design K_P -- " + "; ".join(parts) +
                 "; value = smallest distance to the region boundary", details=details)


def crb_residuals(seed: int = 4, count: int = 200) -> tuple[float, float]:
    """(4.21)-(4.22) on random polynomials with roots σ ± jω: max scaled residual at the pair,
    min scaled residual at a point that is not a root (REQ-PSA-04)."""
    from .gamma_regions import crb_rows

    rng = np.random.default_rng(seed)
    worst, best_miss = 0.0, np.inf
    for _ in range(count):
        sigma, omega = rng.uniform(-5, 5), rng.uniform(0.1, 10)
        q = rng.normal(size=rng.integers(1, 7))
        p = np.polymul([1.0, -2 * sigma, sigma**2 + omega**2], q)  # highest first
        a = p[::-1]
        rows = crb_rows(len(p) - 1, np.array([sigma]), np.array([omega]))[0]
        scale = np.linalg.norm(rows, axis=1) * np.linalg.norm(a)
        worst = max(worst, float(np.max(np.abs(rows @ a) / scale)))
        s2, w2 = sigma + rng.uniform(0.5, 1.5), omega * rng.uniform(1.2, 2.0)
        if np.min(np.abs(np.roots(p) - complex(s2, w2))) > 0.3:
            miss = crb_rows(len(p) - 1, np.array([s2]), np.array([w2]))[0]
            best_miss = min(best_miss, float(np.max(np.abs(miss @ a) / (np.linalg.norm(miss, axis=1) * np.linalg.norm(a)))))
    return worst, best_miss


def _psa04() -> Check:
    worst, miss = crb_residuals()
    return judge("REQ-PSA-04", "CRB matrix (4.21)-(4.22) vanishes for polynomials with roots σ ± jω (general σ)",
                 worst, "<=", 1e-10,
                 explanation=f"200 random polynomials of degree 2-7, σ in [-5, 5]: max scaled residual {worst:.1e}; "
                             f"at points that are no roots the residual stays >= {miss:.1e}",
                 details={"residual_at_roots": worst, "residual_elsewhere_min": miss})


def _psa05(samples: int = 4000, seed: int = 5) -> Check:
    from .parameter_space import admissible

    reg = loop_region_map("q1")
    c2, c1, c0 = crb_quadratic(reg)
    rng = np.random.default_rng(seed)
    kp = rng.uniform(*reg.window[0], samples)
    ki = rng.uniform(*reg.window[1], samples)
    hurwitz = admissible(reg.polys, reg.regions, kp, ki)
    formula = (ki > 0) & (ki < c2 * kp**2 + c1 * kp + c0)
    printed = (ki > 0) & (ki < -0.1736 * kp**2 + 8.333 * kp)
    cells = reg.contains(np.column_stack([kp, ki]))
    decided = ~np.isnan(cells)
    mismatch = int(np.sum(hurwitz != formula))
    return judge("REQ-PSA-05", "Monte-Carlo: Hurwitz <=> inside the (4.33) region", mismatch, "==", 0,
                 explanation=(f"{samples} random (K_P, K_I) in the Fig. 33 window, {int(hurwitz.sum())} Hurwitz; "
                              f"mismatches vs the mapped (4.33) region: {mismatch}; vs the printed coefficients: "
                              f"{int(np.sum(hurwitz != printed))}; vs the cell classification of the boundaries: "
                              f"{int(np.sum(hurwitz[decided] != (cells[decided] == 1)))} "
                              f"({int((~decided).sum())} points undecidable on boundary pixels)"))


# ----------------------------------------------------------------------------- REQ-TAB
def _table_check(loop_id: str) -> Check:
    spec = _loop(loop_id)
    rows = [r for r in loop_analysis(loop_id)["situations"]
            if r["variant"] == "as_published" or (r["name"] == "next_inner_rm" and r["inner_rm"] is not None
                                                  and r["variant"] == "corrected")]
    disagreements, causes = [], []
    for r in rows:
        if r["published"] is None or r["agrees"]:
            continue
        for kind in ("zeros", "poles"):
            if not r["agreement"][kind]:
                disagreements.append((loop_id, r["name"], r["variant"], kind))
        causes.append(f"{r['name']}/{r['variant']} ({r['inner_rm'] or r['structure']}): " + "; ".join(r["causes"]))
    disagreements = sorted(set(disagreements))
    labels = sorted({EXPECTED_DEVIATIONS[d] for d in disagreements if d in EXPECTED_DEVIATIONS})
    expected_only = disagreements and all(d in EXPECTED_DEVIATIONS for d in disagreements)
    agreeing = [f"{r['name']}/{r['variant']}" for r in rows if r["agrees"]]
    return judge(f"REQ-TAB-{spec.table:02d}", f"Table {spec.table} ({loop_id}) zeros/poles recomputed",
                 len(disagreements), "==", 0,
                 expected_deviation="; ".join(labels) if expected_only else None,
                 explanation=f"agree: {', '.join(agreeing) or 'none'}" + (f"; differ: {' | '.join(causes)}." if causes else ""),
                 details={"rows": [{k: r[k] for k in ("name", "variant", "structure", "inner_rm", "agrees",
                                                      "max_abs_error", "note")} for r in rows],
                          "disagreements": [list(d) for d in disagreements]})


def _expected_pole_count(rd: int, situation: str, inner_order: int) -> int:
    """§4.2.4, §4.2.8: RD-1 5 / 6 / 7 / 3 and RD-2 6 / 8 / 4 poles."""
    base = {1: 5, 2: 6}[rd]
    return {"no_pch": base, "next_inner_rm": base + inner_order, "pch": rd + 2}[situation]


def _tab12() -> Check:
    bad, checked = [], 0
    for lid in PUBLISHED:
        spec = _loop(lid)
        for r, v in zip(loop_analysis(lid)["situations"], loop_variants(lid)):
            if r["variant"] != "as_published":
                continue
            inner = 0 if v.model.inner is None else len(v.model.inner.coefficients)
            want = _expected_pole_count(spec.relative_degree, r["name"], inner)
            got, printed = len(r["poles"]), len(r["published"]["poles"])
            checked += 1
            if got != want or printed != want:
                bad.append(f"{lid}/{r['name']}: computed {got}, printed {printed}, expected {want}")
    return judge("REQ-TAB-12", "pole counts RD-1 5/6/7/3, RD-2 6/8/4", len(bad), "==", 0,
                 explanation=f"{checked} situations checked" + (": " + "; ".join(bad) if bad else ", all counts as stated"))


def _max_pole_shift(a: np.ndarray, b: np.ndarray) -> float:
    if len(a) != len(b):
        return np.inf
    return compare(a, b, "poles").max_abs_error


def _tab13() -> Check:
    worst, n = 0.0, 0
    rng = np.random.default_rng(13)
    for lid in PUBLISHED:
        for v in loop_variants(lid):
            if v.situation != "pch":
                continue
            ref = zeros_poles(v.model)[1]
            for factor in (0.5, 2.0, None):
                g = {k: val * (factor if factor else rng.uniform(0.2, 5.0)) for k, val in v.model.gains}
                worst = max(worst, _max_pole_shift(zeros_poles(v.model.with_gains(**g))[1], ref))
                n += 1
    return judge("REQ-TAB-13", "PCH closed loops (4.29)/(4.40) independent of the error-controller gains", float(worst), "<=",
                 1e-6, explanation=f"{n} gain variations (x0.5, x2, random x0.2..5) of all PCH variants: "
                                   f"max pole shift {worst:.1e}")


def _tab14() -> Check:
    worst, n = 0.0, 0
    for lid in PUBLISHED:
        rows = loop_analysis(lid)["situations"]
        ref = {r["variant"]: as_complex(r["zeros"]) for r in rows if r["name"] == "no_pch"}
        for r in rows:
            if r["name"] == "next_inner_rm":
                z = as_complex(r["zeros"])
                base = ref["as_published"]
                worst = max(worst, _max_pole_shift(z, base))
                n += 1
    return judge("REQ-TAB-14", "including the inner RM leaves the zeros unchanged", float(worst), "<=", 1e-6,
                 explanation=f"{n} next_inner_rm variants compared with no_pch: max zero shift {worst:.1e}")


def _tab15() -> Check:
    q, t = loop_analysis("q1")["situations"][0], loop_analysis("theta1")["situations"][0]
    tau_q = 1 / _loop("q1").reference_model.coefficients[0]
    tau_t = 1 / _loop("theta1").reference_model.coefficients[0]
    failures = []

    def without(poles, pole, exact):
        poles = list(poles)
        i = int(np.argmin(np.abs(np.asarray(poles) - pole)))
        ok = abs(poles[i] - pole) <= (1e-6 if exact else 0.01 + 0.005 * abs(pole))
        return np.asarray(poles[:i] + poles[i + 1:]), ok

    cq, okq = without(as_complex(q["poles"]), -1 / tau_q, True)
    ct_, okt = without(as_complex(t["poles"]), -1 / tau_t, True)
    shift = _max_pole_shift(cq, ct_)
    if not (okq and okt) or shift > 1e-6:
        failures.append(f"computed: RM poles found {okq}/{okt}, shared poles differ by {shift:.2g}")
    pq, okq = without(as_complex(q["published"]["poles"]), -1 / tau_q, False)
    pt, okt = without(as_complex(t["published"]["poles"]), -1 / tau_t, False)
    if not (okq and okt) or _max_pole_shift(pq, pt) > 0:
        failures.append("printed: the four shared poles or the RM poles -1/tau differ")
    return judge("REQ-TAB-15", "Tables 3 and 5 share the four error-loop poles, differ only in the RM pole",
                 len(failures), "==", 0,
                 explanation=(f"shared {fmt_list(cq)}; RM poles {-1 / tau_q:.2f} (q1) and {-1 / tau_t:.2f} (theta1); "
                              f"printed shared {fmt_list(pq)}" + ("; " + "; ".join(failures) if failures else "")))


# ----------------------------------------------------------------------------- REQ-STAB
def _stab01() -> Check:
    worst, where = -np.inf, ""
    for lid in PUBLISHED:
        for name in ("no_pch", "next_inner_rm", "pch"):
            entry = _loop(lid).published.get(name)
            if entry:
                m = max(re for re, _ in entry["poles"])
                if m > worst:
                    worst, where = m, f"{lid}/{name}"
    return judge("REQ-STAB-01", "every published pole has a negative real part", float(worst), "<", 0.0,
                 explanation=f"largest printed real part {worst:g} ({where})")


def _stab02() -> Check:
    unstable, n = [], 0
    for lid in PUBLISHED:
        rows = loop_analysis(lid)["situations"]
        for name in ("no_pch", "next_inner_rm", "pch"):
            cand = [r for r in rows if r["name"] == name]
            inner_corrected = [r for r in cand if r["variant"] == "corrected" and r["inner_rm"] is not None]
            for r in inner_corrected or [r for r in cand if r["variant"] == "as_published"]:
                n += 1
                if not r["hurwitz"]:
                    bad = [complex(*p) for p in r["poles"] if p[0] >= 0]
                    unstable.append(((lid, name), f"{lid}/{name} with {r['inner_rm']}: {fmt_list(bad, 3)}"))
    keys = {k for k, _ in unstable}
    labels = sorted({EXPECTED_UNSTABLE[k] for k in keys if k in EXPECTED_UNSTABLE})
    only_expected = bool(unstable) and keys <= set(EXPECTED_UNSTABLE)
    return judge("REQ-STAB-02", "every recomputed situation (physically consistent variant) is Hurwitz",
                 len(unstable), "==", 0, expected_deviation="; ".join(labels) if only_expected else None,
                 explanation=f"{n} situations; unstable: " + ("; ".join(t for _, t in unstable) or "none") + ".")


def _stab03() -> Check:
    rows = {r["name"]: r for r in loop_analysis("q1")["situations"]}
    with_pch = max(p[0] for p in rows["pch"]["poles"])
    without = max(p[0] for p in rows["no_pch"]["poles"])
    return judge("REQ-STAB-03", "q1: PCH moves the poles away from the imaginary axis", round(float(with_pch), 4), "<",
                 round(float(without), 4), reference="-4.37 < -0.21",
                 explanation=f"largest real part with PCH {with_pch:.2f}, without {without:.2f}")


def _stab04() -> Check:
    rows = [(lid, r) for lid in RD2 for r in loop_analysis(lid)["situations"] if r["rd2_integrator_on"] == "e"]
    worst = float(max(max(p[0] for p in r["poles"]) for _, r in rows))
    bad = [f"{lid}/{r['name']}" for lid, r in rows if not r["hurwitz"]]
    return judge("REQ-STAB-04", "RD-2 loops with the integrator on e (Fig. 40) are Hurwitz", round(worst, 6), "info",
                 None, explanation=(f"{len(rows)} situations ({', '.join(sorted({l for l, _ in rows}))}, no_pch and pch): "
                                    f"largest real part {worst:.3f}; " + (f"not Hurwitz: {', '.join(bad)}" if bad
                                                                           else "all Hurwitz")))


def _producers() -> dict:
    """Requirement id -> the function computing its check, in requirement order."""
    out = {"REQ-PSA-01": _psa01, "REQ-PSA-02": _psa02, "REQ-PSA-03": _psa03, "REQ-PSA-04": _psa04,
           "REQ-PSA-05": _psa05}
    out.update({f"REQ-TAB-{s.table:02d}": partial(_table_check, s.id) for s in all_loops() if s.table is not None})
    out.update({"REQ-TAB-12": _tab12, "REQ-TAB-13": _tab13, "REQ-TAB-14": _tab14, "REQ-TAB-15": _tab15,
                "REQ-STAB-01": _stab01, "REQ-STAB-02": _stab02, "REQ-STAB-03": _stab03, "REQ-STAB-04": _stab04})
    return out


def requirement_checks(requirements: Iterable[str] | None = None) -> list[Check]:
    """The linear-analysis checks in requirement order (REQ-PSA, REQ-TAB, REQ-STAB): all of them,
    or those of ``requirements`` (ids without a linear-analysis check are ignored)."""
    wanted = None if requirements is None else set(requirements)
    return [make() for rid, make in _producers().items() if wanted is None or rid in wanted]

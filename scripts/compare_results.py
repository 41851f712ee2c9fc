"""Compare two results.json files check by check (run on demand, e.g. before/after a refactoring).

    python scripts/compare_results.py OLD/results.json NEW/results.json [--rtol 1e-9] [--atol 0]

Checks are matched by (case id, requirement, check name); for each pair the verdict must be
identical and the value equal (numbers to ``--atol`` + ``--rtol`` times the larger magnitude,
lists element by element, everything else exactly).  ``--atol`` is for reports of two machines,
whose values near zero (residuals, neutral modes) differ by round-off that is large relative to
themselves.  Case verdicts and statuses are compared too.  Prints every
difference and a summary line; exit code 0 when nothing differs, 1 otherwise.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path


def _close(a, b, rtol: float, atol: float = 0.0) -> bool:
    if isinstance(a, bool) or isinstance(b, bool):
        return a is b or a == b
    if isinstance(a, (int, float)) and isinstance(b, (int, float)):
        if a == b:
            return True
        if not (math.isfinite(a) and math.isfinite(b)):
            return False
        return abs(a - b) <= atol + rtol * max(abs(a), abs(b))
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(_close(x, y, rtol, atol) for x, y in zip(a, b))
    return a == b


def _checks(doc: dict) -> dict:
    out = {}
    for case in doc["cases"]:
        seen: dict = {}
        for c in case["checks"]:
            key = (case["id"], c["requirement"], c["name"])
            seen[key] = seen.get(key, 0) + 1
            out[key + (seen[key],)] = c
    return out


def compare(old: dict, new: dict, rtol: float, atol: float = 0.0) -> list[str]:
    diffs = []
    old_cases = {c["id"]: c for c in old["cases"]}
    new_cases = {c["id"]: c for c in new["cases"]}
    for cid in sorted(set(old_cases) | set(new_cases)):
        if cid not in new_cases or cid not in old_cases:
            diffs.append(f"case {cid}: only in {'old' if cid in old_cases else 'new'}")
            continue
        for key in ("verdict", "status"):
            if old_cases[cid][key] != new_cases[cid][key]:
                diffs.append(f"case {cid}: {key} {old_cases[cid][key]} -> {new_cases[cid][key]}")
    a, b = _checks(old), _checks(new)
    for key in sorted(set(a) | set(b)):
        label = f"{key[0]} {key[1]} '{key[2]}'" + (f" #{key[3]}" if key[3] > 1 else "")
        if key not in b or key not in a:
            diffs.append(f"check {label}: only in {'old' if key in a else 'new'}")
            continue
        if a[key]["verdict"] != b[key]["verdict"]:
            diffs.append(f"check {label}: verdict {a[key]['verdict']} -> {b[key]['verdict']}")
        if not _close(a[key]["value"], b[key]["value"], rtol, atol):
            diffs.append(f"check {label}: value {a[key]['value']!r} -> {b[key]['value']!r}")
        for field in ("comparator", "threshold", "unit"):
            if a[key].get(field) != b[key].get(field):
                diffs.append(f"check {label}: {field} {a[key].get(field)!r} -> {b[key].get(field)!r}")
    return diffs


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("old", type=Path)
    ap.add_argument("new", type=Path)
    ap.add_argument("--rtol", type=float, default=1e-9, help="relative tolerance of values")
    ap.add_argument("--atol", type=float, default=0.0, help="absolute tolerance of values (in each check's unit)")
    args = ap.parse_args()
    old, new = (json.loads(p.read_text(encoding="utf-8")) for p in (args.old, args.new))
    diffs = compare(old, new, args.rtol, args.atol)
    for line in diffs:
        print(line)
    n = len(_checks(new))
    print(f"{n} checks in the new document, {len(_checks(old))} in the old one; {len(diffs)} difference(s)")
    return 1 if diffs else 0


if __name__ == "__main__":
    sys.exit(main())

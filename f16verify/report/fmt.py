"""Plain-text formatting of check values, thresholds and table cells (shared by HTML and JUnit).

Floats get 6 significant digits (``%.6g``: 288.15, 5.25588, 1.28, 7e-16), NaN and
infinities are spelled out, booleans read yes/no, ``None`` is an em dash, long lists are
shortened with a count of what was left out (the full values stay in ``results.json``).
"""
from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

DASH = "—"
MAX_ITEMS = 12  # list elements shown before shortening
COMPARATOR_SYMBOLS = {"<": "<", "<=": "≤", ">": ">", ">=": "≥", "==": "=", "in": "∈"}


def number(x: float) -> str:
    """A float with up to 6 significant digits; integral values without a decimal point."""
    if math.isnan(x):
        return "NaN"
    if math.isinf(x):
        return "∞" if x > 0 else "−∞"
    if x == 0:
        return "0"
    return format(x, ".6g")


def value(x: Any) -> str:
    """Any JSON value (or None) as compact text."""
    if x is None:
        return DASH
    if isinstance(x, bool):
        return "yes" if x else "no"
    if isinstance(x, int):
        return str(x)
    if isinstance(x, float):
        return number(x)
    if isinstance(x, str):
        return x
    if isinstance(x, Mapping):
        return "{" + ", ".join(f"{k}: {value(v)}" for k, v in x.items()) + "}"
    if isinstance(x, (list, tuple)):
        items = [value(v) for v in x[:MAX_ITEMS]]
        if len(x) > MAX_ITEMS:
            items.append(f"… {len(x) - MAX_ITEMS} more")
        return "[" + ", ".join(items) + "]"
    if hasattr(x, "item"):  # numpy scalar that slipped through
        return value(x.item())
    return str(x)


def with_unit(x: Any, unit: str) -> str:
    """A value followed by its unit (the unit is dropped for text, booleans and None)."""
    text = value(x)
    if unit and isinstance(x, (int, float, list, tuple)) and not isinstance(x, bool):
        return f"{text} {unit}"
    return text


def criterion(comparator: str, threshold: Any, unit: str = "") -> str:
    """The pass criterion of a check, e.g. ``≤ 1e-12 rad/s²`` or ``∈ [5, 20]``; a dash for INFO checks."""
    if comparator == "info":
        return DASH
    sym = COMPARATOR_SYMBOLS.get(comparator, comparator)
    return f"{sym} {with_unit(threshold, unit)}"


def seconds(x: Any) -> str:
    """A wall time in seconds (3 decimals at most), or a dash."""
    if not isinstance(x, (int, float)) or isinstance(x, bool) or not math.isfinite(x):
        return DASH
    return f"{x:.3f}".rstrip("0").rstrip(".") + " s"

"""Type checks of case-file values, with one-line messages naming file, key and problem."""
from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from ..errors import CaseError


class Ctx:
    """Where a problem is (file and key path) for one-line messages."""

    def __init__(self, path: Path | str):
        self.path = str(path)

    def error(self, key: str, problem: str) -> CaseError:
        return CaseError(f"{self.path}: {key}: {problem}")


def typecheck(ctx: Ctx, key: str, value: Any, typ) -> Any:
    """``value`` checked against ``typ`` (float accepts ints and must be finite; ``object``: anything)."""
    if typ is object:
        return value
    if typ is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ctx.error(key, f"expected a number, got {type(value).__name__} {value!r}")
        if not math.isfinite(value):
            raise ctx.error(key, f"expected a finite number, got {value!r}")
        return float(value)
    if typ is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ctx.error(key, f"expected an integer, got {value!r}")
        return value
    if not isinstance(value, typ):
        raise ctx.error(key, f"expected {typ.__name__}, got {type(value).__name__} {value!r}")
    return value


def check_keys(ctx: Ctx, where: str, table: dict, allowed: dict) -> dict:
    """Every key of ``table`` known to ``allowed`` (key -> type) and of its type."""
    out = {}
    for key, value in table.items():
        full = f"{where}.{key}" if where else key
        if key not in allowed:
            raise ctx.error(full, f"unknown key; valid keys: {', '.join(sorted(allowed))}")
        out[key] = typecheck(ctx, full, value, allowed[key])
    return out

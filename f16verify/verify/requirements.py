"""The requirement ids a case may name (spec Sec. 10 and the extension ids of Sec. 12)."""
from __future__ import annotations

from functools import lru_cache

from ..registers import requirements


@lru_cache(maxsize=None)
def requirement_ids() -> frozenset[str]:
    return frozenset(r["id"] for r in requirements())

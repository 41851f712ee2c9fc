"""The requirement ids of spec Sec. 10 (shipped in ``data/requirements.json``)."""
from __future__ import annotations

import json
from functools import lru_cache
from importlib import resources


@lru_cache(maxsize=None)
def requirement_ids() -> frozenset[str]:
    data = json.loads(resources.files("f16verify").joinpath("data", "requirements.json").read_text(encoding="utf-8"))
    return frozenset(r["id"] for r in data["requirements"])

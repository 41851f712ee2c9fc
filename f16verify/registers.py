"""Requirement, assumption, reconstruction and inconsistency registers (spec Sec. 10, 8.4, 11).

The registers are shipped as package data (``f16verify/data/requirements.json`` and
``f16verify/data/spec_register.json``); the loaders return fresh copies, so callers may
mutate what they get.  Data only: the verification names requirement ids and inconsistencies
from here, the report their texts.
"""
from __future__ import annotations

import copy
import json
from functools import lru_cache
from importlib import resources
from typing import Any


@lru_cache(maxsize=None)
def _load(name: str) -> dict[str, Any]:
    text = resources.files("f16verify").joinpath("data", name).read_text(encoding="utf-8")
    return json.loads(text)


def requirements() -> list[dict[str, str]]:
    """Every requirement of spec Sec. 10: ``id``, ``group``, ``claim``, ``source`` (spec order)."""
    return copy.deepcopy(_load("requirements.json")["requirements"])


def assumptions() -> list[dict[str, str]]:
    """Assumption register A-01 … A-14: ``id``, ``subject``, ``default``, ``why``."""
    return copy.deepcopy(_load("spec_register.json")["assumptions"])


def reconstructions() -> list[dict[str, str]]:
    """Reconstructions R-01 … R-25: ``id``, ``item``, ``text``, ``confidence``."""
    return copy.deepcopy(_load("spec_register.json")["reconstructions"])


def inconsistencies() -> list[dict[str, str]]:
    """Thesis inconsistencies I-01 … I-20: ``id``, ``where``, ``finding``, ``consequence``."""
    return copy.deepcopy(_load("spec_register.json")["inconsistencies"])


def pole_matching() -> str:
    """The rule by which a recomputed pole or zero matches a published one (Tables 3-11)."""
    return str(_load("requirements.json")["pole_matching"])


def lookup() -> dict[str, dict[str, str]]:
    """All register entries (REQ-, A-, R-, I-) by id, each with a ``kind`` and a one-line ``text``."""
    out: dict[str, dict[str, str]] = {}
    for r in requirements():
        out[r["id"]] = {"kind": "requirement", "text": r["claim"], **r}
    for a in assumptions():
        out[a["id"]] = {"kind": "assumption", "text": f"{a['subject']}: {a['default']} ({a['why']})", **a}
    for r in reconstructions():
        out[r["id"]] = {"kind": "reconstruction", "text": f"{r['item']}: {r['text']}", **r}
    for i in inconsistencies():
        out[i["id"]] = {"kind": "inconsistency", "text": f"{i['where']}: {i['finding']}", **i}
    return out

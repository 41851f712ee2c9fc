"""Disk memo of ``stability`` command results (so a repeated call needs no python-control import).

python-control costs ~1.2 s to import on a 2-core machine, several times the analysis of one loop.
Results are stored under ``~/.cache/f16verify/stability/`` keyed on the command's arguments and
a hash of every source and data file the analysis reads, so an edit of the code, the published
tables or the designed gains invalidates them.  ``F16VERIFY_NO_CACHE=1`` disables the memo.
"""
from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path
from typing import Any

_PKG = Path(__file__).resolve().parents[1]
_SOURCES = ("analysis/*.py", "fcs/*.py", "plant/actuators.py", "data/*.json", "verify/checks.py", "errors.py")


def _folder() -> Path:
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "f16verify" / "stability"


def key(arguments: dict[str, Any]) -> str:
    h = hashlib.sha256(json.dumps(arguments, sort_keys=True).encode())
    for pattern in _SOURCES:
        for f in sorted(_PKG.glob(pattern)):
            h.update(f.name.encode())
            h.update(f.read_bytes())
    return h.hexdigest()[:24]


def enabled() -> bool:
    return os.environ.get("F16VERIFY_NO_CACHE") != "1"


def load(k: str) -> Any | None:
    path = _folder() / f"{k}.json"
    if not enabled() or not path.is_file():
        return None
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        return None


def store(k: str, value: Any) -> None:
    if not enabled():
        return
    try:
        folder = _folder()
        folder.mkdir(parents=True, exist_ok=True)
        tmp = folder / f"{k}.json.tmp{os.getpid()}"
        tmp.write_text(json.dumps(value))
        tmp.replace(folder / f"{k}.json")
    except OSError:  # a read-only home must not break the command
        pass

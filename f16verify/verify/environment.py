"""Environment stamp of a run: the ``tool`` and ``environment`` blocks of the results document
(:mod:`f16verify.schema`)."""
from __future__ import annotations

import platform
import subprocess
from importlib import metadata
from pathlib import Path
from typing import Any

import f16verify

_PACKAGES = {"numpy": "numpy", "scipy": "scipy", "control": "control", "numba": "numba"}


def _version(dist: str) -> str:
    try:
        return metadata.version(dist)
    except metadata.PackageNotFoundError:
        return "not installed"


def _git(args: list[str], cwd: Path) -> str | None:
    try:
        out = subprocess.run(["git", *args], cwd=cwd, capture_output=True, text=True, timeout=10, check=True)
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout.strip()


def git_revision() -> str | None:
    """Short commit of the checkout the package is imported from, ``-dirty`` when tracked files
    differ from it; None when the package does not live in a git work tree of its own."""
    pkg = Path(f16verify.__file__).resolve().parent
    top = _git(["rev-parse", "--show-toplevel"], pkg)
    # an installed package inside some other repository (e.g. a venv in a project) must not report that repo
    if not top or Path(top).resolve() != pkg.parent:
        return None
    rev = _git(["rev-parse", "--short", "HEAD"], pkg)
    if not rev:
        return None
    dirty = _git(["status", "--porcelain", "--untracked-files=no"], pkg)
    return rev + ("-dirty" if dirty else "")


def environment_stamp() -> dict[str, Any]:
    """``{"tool": {...}, "environment": {...}}`` as in schema ``f16verify-results/1``."""
    from ..plant.tables import data_checksum

    env = {"python": platform.python_version()}
    env.update({key: _version(dist) for key, dist in _PACKAGES.items()})
    env["platform"] = platform.platform()
    env["data_sha256"] = data_checksum()
    return {"tool": {"name": "f16verify", "version": f16verify.__version__, "git_revision": git_revision()},
            "environment": env}

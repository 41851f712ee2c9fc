"""One place that decides how the numerical kernels are compiled.

The plant, the on-board model and the closed-loop integrator are written in the
subset of Python that numba compiles (scalars, numpy arrays, tuples).  They are
decorated with :func:`njit` from here; ``F16VERIFY_NO_JIT=1`` runs them as plain
Python (slow, but handy for a debugger or coverage).

Compiled code is cached on disk so that only the first run on a machine pays the
compile cost (the benchmarks report it).  numba keys a cached function on its own
source file only, not on the functions it calls in other modules, so an edited
helper could leave a stale compiled caller behind.  The cache therefore lives in a
folder named after a hash of every kernel source file of the package: any change
gives a fresh cache, and the folders of all but the ``KEEP_CACHES`` most recently written
other versions are then deleted.  ``NUMBA_CACHE_DIR`` set by the user still wins.
"""
from __future__ import annotations

import hashlib
import os
from pathlib import Path

_PKG = Path(__file__).resolve().parent
_KERNEL_DIRS = ("plant", "fcs", "sim")
KEEP_CACHES = 3  # compiled-kernel folders of other source versions kept beside the current one


def _source_hash() -> str:
    h = hashlib.sha256()
    for sub in _KERNEL_DIRS:
        for f in sorted((_PKG / sub).glob("*.py")):
            h.update(f.name.encode())
            h.update(f.read_bytes())
    h.update((_PKG / "_jit.py").read_bytes())
    return h.hexdigest()[:16]


def _cache_dir() -> str:
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return os.path.join(base, "f16verify", f"numba-{_source_hash()}")


def _prune_old_caches(current: Path) -> None:
    """Delete the compiled kernels of source versions no longer in use (a new version starts)."""
    import shutil

    try:
        others = [d for d in current.parent.glob("numba-*") if d.is_dir() and d != current]
        others.sort(key=lambda d: d.stat().st_mtime, reverse=True)
        for d in others[KEEP_CACHES:]:
            shutil.rmtree(d, ignore_errors=True)
    except OSError:  # a cache that cannot be tidied is no reason to stop
        pass


if os.environ.get("F16VERIFY_NO_JIT") == "1":  # pragma: no cover - debug aid

    def njit(func=None, **_kwargs):
        if func is not None:
            return func
        return lambda f: f

else:
    import numba

    if not os.environ.get("NUMBA_CACHE_DIR"):
        numba.config.CACHE_DIR = _cache_dir()
        if not os.path.isdir(numba.config.CACHE_DIR):
            _prune_old_caches(Path(numba.config.CACHE_DIR))

    def njit(func=None, **kwargs):
        kwargs.setdefault("cache", True)
        decorator = numba.njit(**kwargs)
        return decorator(func) if func is not None else decorator

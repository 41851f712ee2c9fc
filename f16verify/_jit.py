"""One place that decides how the numerical kernels are compiled.

The plant, the on-board model and the closed-loop integrator are written in the
subset of Python that numba compiles (scalars, numpy arrays, tuples).  They are
decorated with :func:`njit` from here; ``F16VERIFY_NO_JIT=1`` runs them as plain
Python (slow, but handy for a debugger or coverage).  Compiled code is cached on
disk next to the modules, so only the first run on a machine pays the compile
cost (the benchmarks report it).
"""
from __future__ import annotations

import os

if os.environ.get("F16VERIFY_NO_JIT") == "1":  # pragma: no cover - debug aid

    def njit(func=None, **_kwargs):
        return func if func is not None else (lambda f: f)

else:
    import numba

    def njit(func=None, **kwargs):
        kwargs.setdefault("cache", True)
        decorator = numba.njit(**kwargs)
        return decorator(func) if func is not None else decorator

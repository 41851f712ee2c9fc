"""The shipped TP-1538 aerodynamic and engine tables, loaded once, as compiled-kernel arrays.

Data file: ``data/f16_tp1538.json`` (provenance in ``data/PROVENANCE.md``).  Layout of the
arrays handed to the kernels (all angles in degrees, as in the tables):

* ``elev[k, i, j]`` on ALPHA1 x DH1 — the elevator tables C_X,d, C_Z,d, C_m,d (k = EX, EZ, EM);
* ``atab[k, i]`` on ALPHA1 — alpha-only tables (k = LEF_X ... DCM below).  The
  leading-edge-flap tables are defined on ALPHA2 (-20...45 deg) only and are *held at their
  45 deg values* above 45 deg (A-06, Sonneveldt's clamp): they are extended onto ALPHA1 with
  that constant, which makes the interpolant identical to evaluating them at min(alpha, 45);
* ``eta_el[j]`` on DH1 — elevator-effectiveness factor multiplying C_m,d;
* ``ds[i, j]`` on ALPHA1 x DH3 — Sonneveldt's deep-stall increment (zero for Russell).

The ``gradient`` derivative mode (A-07, thesis 2.7.5) interpolates precomputed derivative
tables built here with MATLAB ``gradient`` semantics: (f[i+1]-f[i-1])/(x[i+1]-x[i-1]) in the
interior, one-sided first differences at the edges; second derivatives apply the operator
twice.  For the LEF tables the operator runs on their native ALPHA2 grid and the result is
held above 45 deg like the values.
"""
from __future__ import annotations

import hashlib
import json
from functools import lru_cache
from importlib import resources
from typing import NamedTuple

import numpy as np

DATA_FILE = "f16_tp1538.json"

# elevator-table indices
EX, EZ, EM = 0, 1, 2
# alpha-table indices
LEF_X, LEF_Z, LEF_M, XQ, ZQ, MQ, DXQ_LEF, DZQ_LEF, DMQ_LEF, DCM = range(10)
_ALPHA_TABLES = (
    ("CX_lef", True), ("CZ_lef", True), ("Cm_lef", True),
    ("CXq", False), ("CZq", False), ("Cmq", False),
    ("delta_CXq_lef", True), ("delta_CZq_lef", True), ("delta_Cmq_lef", True),
    ("delta_Cm", False),
)  # (name, defined on ALPHA2 and held above 45 deg)

VARIANTS = ("sonneveldt", "russell")


class AeroTables(NamedTuple):
    """Arrays of one aerodynamic data variant, as the compiled kernels take them."""

    alpha: np.ndarray  # ALPHA1 breakpoints [deg]
    dh1: np.ndarray  # DH1 breakpoints [deg]
    dh3: np.ndarray  # DH3 breakpoints [deg]
    elev: np.ndarray  # (3, 20, 5)
    atab: np.ndarray  # (10, 20)
    eta_el: np.ndarray  # (5,)
    ds: np.ndarray  # (20, 7)
    # gradient-mode derivative tables (per degree, per degree^2)
    elev_a: np.ndarray
    elev_e: np.ndarray
    elev_aa: np.ndarray
    elev_ee: np.ndarray
    atab_a: np.ndarray
    atab_aa: np.ndarray
    eta_el_e: np.ndarray
    eta_el_ee: np.ndarray
    ds_a: np.ndarray
    ds_e: np.ndarray
    ds_aa: np.ndarray
    ds_ee: np.ndarray


class EngineTables(NamedTuple):
    """Stevens & Lewis thrust tables in SI on (altitude [m], Mach); throttle grid {0, 0.77, 1}."""

    altitude: np.ndarray  # (6,)
    mach: np.ndarray  # (6,)
    thrust: np.ndarray  # (3, 6, 6): idle, military, maximum [N]
    throttle: np.ndarray  # (3,) = 0, 0.77, 1.0


def matlab_gradient(f: np.ndarray, x: np.ndarray, axis: int = 0) -> np.ndarray:
    """Derivative table with MATLAB ``gradient`` semantics on a non-uniform grid."""
    f = np.moveaxis(np.asarray(f, dtype=float), axis, 0)
    g = np.empty_like(f)
    g[0] = (f[1] - f[0]) / (x[1] - x[0])
    g[-1] = (f[-1] - f[-2]) / (x[-1] - x[-2])
    xs = x.reshape((-1,) + (1,) * (f.ndim - 1))
    g[1:-1] = (f[2:] - f[:-2]) / (xs[2:] - xs[:-2])
    return np.moveaxis(g, 0, axis)


@lru_cache(maxsize=None)
def raw_data() -> dict:
    """The shipped data file as a dict (read once)."""
    return json.loads(resources.files("f16verify.plant").joinpath("data", DATA_FILE).read_text())


@lru_cache(maxsize=None)
def data_checksum() -> str:
    """SHA-256 of the shipped data file (for the report's environment stamp)."""
    blob = resources.files("f16verify.plant").joinpath("data", DATA_FILE).read_bytes()
    return hashlib.sha256(blob).hexdigest()


def _hold_to_alpha1(values: np.ndarray, n1: int) -> np.ndarray:
    out = np.empty(n1)
    out[: values.size] = values
    out[values.size:] = values[-1]
    return out


@lru_cache(maxsize=None)
def aero_tables(variant: str = "sonneveldt") -> AeroTables:
    """Build the arrays of data variant ``sonneveldt`` (default, A-05) or ``russell``."""
    if variant not in VARIANTS:
        raise ValueError(f"unknown aerodynamic data variant {variant!r}; choose one of {', '.join(VARIANTS)}")
    d = raw_data()
    bp = d["breakpoints"]
    alpha = np.array(bp["ALPHA1"], float)
    alpha2 = np.array(bp["ALPHA2"], float)
    dh1 = np.array(bp["DH1"], float)
    dh3 = np.array(bp["DH3"], float)
    tabs = d["aero_beta0"]
    assert np.array_equal(alpha[: alpha2.size], alpha2)

    elev = np.array([tabs[k]["values"] for k in ("CX", "CZ", "Cm")], float)
    son = d["variants"]["sonneveldt"]
    atab = np.empty((len(_ALPHA_TABLES), alpha.size))
    atab_a = np.empty_like(atab)
    atab_aa = np.empty_like(atab)
    for k, (name, on_alpha2) in enumerate(_ALPHA_TABLES):
        src = son[name] if (name == "Cmq" and variant == "sonneveldt") else tabs[name]
        v = np.array(src["values"], float)
        grid = alpha2 if on_alpha2 else alpha
        g1 = matlab_gradient(v, grid)
        g2 = matlab_gradient(g1, grid)
        if on_alpha2:
            v, g1, g2 = (_hold_to_alpha1(a, alpha.size) for a in (v, g1, g2))
        atab[k], atab_a[k], atab_aa[k] = v, g1, g2
    eta_el = np.array(tabs["eta_el"]["values"], float)
    if variant == "sonneveldt":
        ds = np.array(son["delta_Cm_ds"]["values"], float)
    else:
        ds = np.zeros((alpha.size, dh3.size))

    def both(t, axis, grid):
        g1 = matlab_gradient(t, grid, axis)
        return g1, matlab_gradient(g1, grid, axis)

    elev_a, elev_aa = both(elev, 1, alpha)
    elev_e, elev_ee = both(elev, 2, dh1)
    eta_el_e, eta_el_ee = both(eta_el, 0, dh1)
    ds_a, ds_aa = both(ds, 0, alpha)
    ds_e, ds_ee = both(ds, 1, dh3)
    arrays = AeroTables(
        alpha, dh1, dh3, elev, atab, eta_el, ds,
        elev_a, elev_e, elev_aa, elev_ee, atab_a, atab_aa, eta_el_e, eta_el_ee, ds_a, ds_e, ds_aa, ds_ee,
    )
    for a in arrays:
        a.setflags(write=False)
    return arrays


@lru_cache(maxsize=None)
def engine_tables() -> EngineTables:
    """Thrust map of A-04: idle / military / maximum on the 0, 0.77, 1.0 throttle grid."""
    e = raw_data()["engine"]
    thrust = np.array([e["thrust_idle_N"], e["thrust_mil_N"], e["thrust_max_N"]], float)
    t = EngineTables(np.array(e["altitude_m"], float), np.array(e["mach"], float), thrust,
                     np.array([0.0, 0.77, 1.0]))
    for a in t:
        a.setflags(write=False)
    return t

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

The ``smooth`` array (beyond the thesis) holds interpolating cubic splines of the same tables
as per-cell polynomials (:mod:`.smooth`).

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

from .._jit import borrowed, ensure_kernels, njit
from . import smooth as SM
from .smooth import smooth_coefficients

DATA_FILE = "f16_tp1538.json"

# Every table lives in one array ``tab[k, i, j]`` (alpha index i on ALPHA1, eta index j);
# alpha-only tables use column j = 0, eta-only tables (eta_el) row i = 0.  The breakpoints are
# the rows of ``grid``: ALPHA1 (20), DH1 (5, padded with NaN), DH3 (7).  Two arrays instead
# of dozens keep the compiled calls cheap (each array argument is a struct passed by value).
G_ALPHA, G_DH1, G_DH3 = 0, 1, 2
N_ALPHA1, N_DH1, N_DH3 = 20, 5, 7  # breakpoints per grid row (the rest is NaN padding)
# value tables
CXD, CZD, CMD, DS, ETA_EL = 0, 1, 2, 3, 4
LEF_X, LEF_Z, LEF_M, XQ, ZQ, MQ, DXQ_LEF, DZQ_LEF, DMQ_LEF, DCM = range(5, 15)
# gradient-mode derivative tables: elevator tables (d/da, d/de, d2/da2, d2/de2)
CXD_A, CZD_A, CMD_A, CXD_E, CZD_E, CMD_E, CXD_AA, CZD_AA, CMD_AA, CXD_EE, CZD_EE, CMD_EE = range(15, 27)
DS_A, DS_E, DS_AA, DS_EE = range(27, 31)
ETA_EL_E, ETA_EL_EE = 31, 32
ALPHA_A0 = 33  # d/da of alpha-table k is ALPHA_A0 + (k - LEF_X); d2/da2 follows at ALPHA_AA0
ALPHA_AA0 = ALPHA_A0 + 10
N_TABLES = ALPHA_AA0 + 10

_ALPHA_TABLES = (
    ("CX_lef", True), ("CZ_lef", True), ("Cm_lef", True),
    ("CXq", False), ("CZq", False), ("Cmq", False),
    ("delta_CXq_lef", True), ("delta_CZq_lef", True), ("delta_Cmq_lef", True),
    ("delta_Cm", False),
)  # (name, defined on ALPHA2 and held above 45 deg), in the order LEF_X ... DCM

VARIANTS = ("sonneveldt", "russell")


class AeroTables(NamedTuple):
    """Arrays of one aerodynamic data variant, as the compiled kernels take them.

    ``smooth`` holds the per-cell bicubic coefficients of the interpolating cubic splines
    (derivative mode / plant surface ``smooth``, beyond the thesis; layout in :mod:`.smooth`).
    """

    tab: np.ndarray  # (N_TABLES, 20, 7)
    grid: np.ndarray  # (3, 20): ALPHA1, DH1, DH3 breakpoints [deg], NaN-padded
    smooth: np.ndarray  # (smooth.N_SMOOTH, 19, 6, 4, 4)

    @property
    def alpha(self) -> np.ndarray:
        return self.grid[G_ALPHA]

    @property
    def dh1(self) -> np.ndarray:
        return self.grid[G_DH1, :5]

    @property
    def dh3(self) -> np.ndarray:
        return self.grid[G_DH3, :7]


class EngineTables(NamedTuple):
    """Stevens & Lewis thrust tables in SI on (altitude [m], Mach); throttle grid {0, 0.77, 1}."""

    thrust: np.ndarray  # (3, 6, 6): idle, military, maximum [N]
    grid: np.ndarray  # (2, 6): altitude [m], Mach

    @property
    def altitude(self) -> np.ndarray:
        return self.grid[0]

    @property
    def mach(self) -> np.ndarray:
        return self.grid[1]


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
    son = d["variants"]["sonneveldt"]
    assert np.array_equal(alpha[: alpha2.size], alpha2)
    # DH1 is a subset of DH3: the DH3 breakpoints delimit every piece of the elevator tables
    # (the analytical q-dot inversion of fcs/inversion.py solves segment by segment on them)
    assert np.all(np.isin(dh1, dh3))
    tab = np.zeros((N_TABLES, alpha.size, 7))
    elevator_values, alpha_values = [], []

    def put2(k, values, ncol):
        tab[k, :, :ncol] = values

    for k, name in zip((CXD, CZD, CMD), ("CX", "CZ", "Cm")):
        v = np.array(tabs[name]["values"], float)
        elevator_values.append(v)
        put2(k, v, 5)
        g_a = matlab_gradient(v, alpha, 0)
        g_e = matlab_gradient(v, dh1, 1)
        put2(CXD_A + k, g_a, 5)
        put2(CXD_E + k, g_e, 5)
        put2(CXD_AA + k, matlab_gradient(g_a, alpha, 0), 5)
        put2(CXD_EE + k, matlab_gradient(g_e, dh1, 1), 5)
    ds = np.array(son["delta_Cm_ds"]["values"], float) if variant == "sonneveldt" else np.zeros((alpha.size, 7))
    put2(DS, ds, 7)
    ds_a, ds_e = matlab_gradient(ds, alpha, 0), matlab_gradient(ds, dh3, 1)
    put2(DS_A, ds_a, 7)
    put2(DS_E, ds_e, 7)
    put2(DS_AA, matlab_gradient(ds_a, alpha, 0), 7)
    put2(DS_EE, matlab_gradient(ds_e, dh3, 1), 7)
    eta_el = np.array(tabs["eta_el"]["values"], float)
    tab[ETA_EL, 0, :5] = eta_el
    g1 = matlab_gradient(eta_el, dh1)
    tab[ETA_EL_E, 0, :5] = g1
    tab[ETA_EL_EE, 0, :5] = matlab_gradient(g1, dh1)
    for n, (name, on_alpha2) in enumerate(_ALPHA_TABLES):
        src = son[name] if (name == "Cmq" and variant == "sonneveldt") else tabs[name]
        v = np.array(src["values"], float)
        grid = alpha2 if on_alpha2 else alpha
        alpha_values.append((v, on_alpha2))
        g1 = matlab_gradient(v, grid)
        g2 = matlab_gradient(g1, grid)
        if on_alpha2:
            v, g1, g2 = (_hold_to_alpha1(a, alpha.size) for a in (v, g1, g2))
        tab[LEF_X + n, :, 0], tab[ALPHA_A0 + n, :, 0], tab[ALPHA_AA0 + n, :, 0] = v, g1, g2
    grid = np.full((3, alpha.size), np.nan)
    grid[G_ALPHA] = alpha
    grid[G_DH1, :5] = dh1
    grid[G_DH3, :7] = dh3
    tab.setflags(write=False)
    grid.setflags(write=False)
    sc = smooth_coefficients(alpha, alpha2, dh1, dh3, elevator_values, ds, eta_el, alpha_values)
    return AeroTables(tab, grid, sc)


@lru_cache(maxsize=None)
def engine_tables() -> EngineTables:
    """Thrust map of A-04: idle / military / maximum on the 0, 0.77, 1.0 throttle grid."""
    e = raw_data()["engine"]
    thrust = np.array([e["thrust_idle_N"], e["thrust_mil_N"], e["thrust_max_N"]], float)
    grid = np.array([e["altitude_m"], e["mach"]], float)
    thrust.setflags(write=False)
    grid.setflags(write=False)
    return EngineTables(thrust, grid)


def smooth_node_errors(tables: AeroTables, raw: dict, variant: str = "sonneveldt") -> dict[str, float]:
    """Largest |spline - table entry| at each table's own breakpoints (should be round-off).

    ``tables``: the arrays of :func:`aero_tables`; ``raw``: the data file dict (:func:`raw_data`).
    The held LEF tables are also checked above 45 deg (ALPHA1 nodes, constant value).
    """
    ensure_kernels()
    sc = tables.smooth
    bp = raw["breakpoints"]
    a1 = np.array(bp["ALPHA1"])
    dh1, dh3 = np.array(bp["DH1"]), np.array(bp["DH3"])
    tabs, son = raw["aero_beta0"], raw["variants"]["sonneveldt"]

    def at2(k, x, y, i, j):
        ii, jj = min(i, x.size - 2), min(j, y.size - 2)
        return SM.poly2(sc, k, ii, x[i] - x[ii], jj, y[j] - y[jj])[0]

    out = {}
    for k, name in ((SM.S_CXD, "CX"), (SM.S_CZD, "CZ"), (SM.S_CMD, "Cm")):
        v = np.array(tabs[name]["values"], float)
        out[name] = max(abs(at2(k, a1, dh1, i, j) - v[i, j]) for i in range(a1.size) for j in range(dh1.size))
    ds = np.array(son["delta_Cm_ds"]["values"], float) if variant == "sonneveldt" else np.zeros((a1.size, dh3.size))
    out["delta_Cm_ds"] = max(abs(at2(SM.S_DS, a1, dh3, i, j) - ds[i, j]) for i in range(a1.size) for j in range(dh3.size))
    el = np.array(tabs["eta_el"]["values"], float)
    out["eta_el"] = max(abs(SM.poly1_eta(sc, SM.S_ETA_EL, min(j, dh1.size - 2), dh1[j] - dh1[min(j, dh1.size - 2)])[0] - el[j])
                        for j in range(dh1.size))
    for n, (name, on_alpha2) in enumerate(_ALPHA_TABLES):
        src = son[name] if (name == "Cmq" and variant == "sonneveldt") else tabs[name]
        v = np.array(src["values"], float)
        err = 0.0
        for i in range(a1.size):
            ii = min(i, a1.size - 2)
            want = v[min(i, v.size - 1)]  # held at the 45-deg value above 45 deg (ALPHA2 tables)
            err = max(err, abs(SM.poly1_alpha(sc, SM.S_ALPHA0 + n, ii, a1[i] - a1[ii])[0] - want))
        out[name] = err
    return out


@njit
def borrowed_aero(t):
    """``t`` (:class:`AeroTables`) with borrowed arrays (:func:`~f16verify._jit.borrowed`): valid while ``t`` lives."""
    return AeroTables(tab=borrowed(t.tab), grid=borrowed(t.grid), smooth=borrowed(t.smooth))


@njit
def borrowed_engine(e):
    """``e`` (:class:`EngineTables`) with borrowed arrays: valid while ``e`` lives."""
    return EngineTables(thrust=borrowed(e.thrust), grid=borrowed(e.grid))

"""Aerodynamic coefficient build-up of the TP-1538 model (thesis eqs. 2.27-2.33, spec Sec. 2.7).

With alpha and the elevator eta in degrees inside the tables and q_hat = q*cbar/(2V):

* C_X = C_X,d(a,e) + [C_X,lef(a) - C_X,d(a,0)] + q_hat [C_X,q(a) + dC_X,q,lef(a)]      (2.29)
* C_Z = likewise                                                                      (2.30)
* C_m = C_Z (x_ref - x_cg)/cbar + eta_el(e) C_m,d(a,e) + [C_m,lef(a) - C_m,d(a,0)]
        + q_hat [C_m,q(a) + dC_m,q,lef(a)] + dC_m(a) + dC_m,ds(a,e)                   (2.33)

The leading-edge flap is undeflected (full LEF increment), the cg-transfer arm is a fraction
of the chord (R-05/I-11), ``eta_el`` is included by default (spec 2.7.2, option to drop it).

The same kernel returns the partial derivatives the inversions need (spec Sec. 2.7.5), per
radian, in one of two modes:

* ``GRADIENT`` (default, A-07): the thesis' precomputed derivative tables, interpolated;
* ``EXACT``: the slope of the multilinear interpolant (second derivatives are zero).
"""
from __future__ import annotations

import math

from .._jit import njit
from . import tables as T
from .interp import bilin, bilin_slopes, cell, lin1, slope1

GRADIENT, EXACT = 0, 1
DERIVATIVE_MODES = {"gradient": GRADIENT, "exact": EXACT}

# layout of the coefficient vector written by ``coefficients_kernel``
(CX, CZ, CM, CX_A, CZ_A, CM_A, CX_E, CZ_E, CM_E,
 CX_AA, CZ_AA, CM_AA, CX_EE, CZ_EE, CM_EE) = range(15)
N_COEF = 15

_D = 180.0 / math.pi
_D2 = _D * _D


@njit
def coefficients_kernel(tabs, alpha_deg, eta_deg, qhat, cg_arm, use_eta_el, want_derivs, mode, out):
    """Total coefficients (and, if ``want_derivs``, their alpha/eta partials per rad) into ``out``.

    The caller guarantees the arguments are inside the envelope.
    """
    ia, wa = cell(tabs.alpha, alpha_deg)
    ie, we = cell(tabs.dh1, eta_deg)
    i3, w3 = cell(tabs.dh3, eta_deg)
    ie0, we0 = cell(tabs.dh1, 0.0)
    el = tabs.elev
    at = tabs.atab

    cxd = bilin(el[T.EX], ia, wa, ie, we)
    czd = bilin(el[T.EZ], ia, wa, ie, we)
    cmd = bilin(el[T.EM], ia, wa, ie, we)
    cx0 = bilin(el[T.EX], ia, wa, ie0, we0)
    cz0 = bilin(el[T.EZ], ia, wa, ie0, we0)
    cm0 = bilin(el[T.EM], ia, wa, ie0, we0)
    eta_el = lin1(tabs.eta_el, ie, we) if use_eta_el else 1.0
    ds = bilin(tabs.ds, ia, wa, i3, w3)

    cx = cxd + (lin1(at[T.LEF_X], ia, wa) - cx0) + qhat * (lin1(at[T.XQ], ia, wa) + lin1(at[T.DXQ_LEF], ia, wa))
    cz = czd + (lin1(at[T.LEF_Z], ia, wa) - cz0) + qhat * (lin1(at[T.ZQ], ia, wa) + lin1(at[T.DZQ_LEF], ia, wa))
    cm = (cz * cg_arm + eta_el * cmd + (lin1(at[T.LEF_M], ia, wa) - cm0)
          + qhat * (lin1(at[T.MQ], ia, wa) + lin1(at[T.DMQ_LEF], ia, wa))
          + lin1(at[T.DCM], ia, wa) + ds)
    out[CX] = cx
    out[CZ] = cz
    out[CM] = cm
    if not want_derivs:
        return

    if mode == GRADIENT:
        # derivative tables, interpolated like the tables themselves (thesis 2.7.5)
        cxd_a = bilin(tabs.elev_a[T.EX], ia, wa, ie, we)
        czd_a = bilin(tabs.elev_a[T.EZ], ia, wa, ie, we)
        cmd_a = bilin(tabs.elev_a[T.EM], ia, wa, ie, we)
        cx0_a = bilin(tabs.elev_a[T.EX], ia, wa, ie0, we0)
        cz0_a = bilin(tabs.elev_a[T.EZ], ia, wa, ie0, we0)
        cm0_a = bilin(tabs.elev_a[T.EM], ia, wa, ie0, we0)
        cxd_e = bilin(tabs.elev_e[T.EX], ia, wa, ie, we)
        czd_e = bilin(tabs.elev_e[T.EZ], ia, wa, ie, we)
        cmd_e = bilin(tabs.elev_e[T.EM], ia, wa, ie, we)
        cxd_aa = bilin(tabs.elev_aa[T.EX], ia, wa, ie, we)
        czd_aa = bilin(tabs.elev_aa[T.EZ], ia, wa, ie, we)
        cmd_aa = bilin(tabs.elev_aa[T.EM], ia, wa, ie, we)
        cx0_aa = bilin(tabs.elev_aa[T.EX], ia, wa, ie0, we0)
        cz0_aa = bilin(tabs.elev_aa[T.EZ], ia, wa, ie0, we0)
        cm0_aa = bilin(tabs.elev_aa[T.EM], ia, wa, ie0, we0)
        cxd_ee = bilin(tabs.elev_ee[T.EX], ia, wa, ie, we)
        czd_ee = bilin(tabs.elev_ee[T.EZ], ia, wa, ie, we)
        cmd_ee = bilin(tabs.elev_ee[T.EM], ia, wa, ie, we)
        aa = tabs.atab_a
        a2 = tabs.atab_aa
        lx_a, lz_a, lm_a = lin1(aa[T.LEF_X], ia, wa), lin1(aa[T.LEF_Z], ia, wa), lin1(aa[T.LEF_M], ia, wa)
        qx_a = lin1(aa[T.XQ], ia, wa) + lin1(aa[T.DXQ_LEF], ia, wa)
        qz_a = lin1(aa[T.ZQ], ia, wa) + lin1(aa[T.DZQ_LEF], ia, wa)
        qm_a = lin1(aa[T.MQ], ia, wa) + lin1(aa[T.DMQ_LEF], ia, wa)
        dcm_a = lin1(aa[T.DCM], ia, wa)
        lx_aa, lz_aa, lm_aa = lin1(a2[T.LEF_X], ia, wa), lin1(a2[T.LEF_Z], ia, wa), lin1(a2[T.LEF_M], ia, wa)
        qx_aa = lin1(a2[T.XQ], ia, wa) + lin1(a2[T.DXQ_LEF], ia, wa)
        qz_aa = lin1(a2[T.ZQ], ia, wa) + lin1(a2[T.DZQ_LEF], ia, wa)
        qm_aa = lin1(a2[T.MQ], ia, wa) + lin1(a2[T.DMQ_LEF], ia, wa)
        dcm_aa = lin1(a2[T.DCM], ia, wa)
        eta_e = lin1(tabs.eta_el_e, ie, we) if use_eta_el else 0.0
        eta_ee = lin1(tabs.eta_el_ee, ie, we) if use_eta_el else 0.0
        ds_a = bilin(tabs.ds_a, ia, wa, i3, w3)
        ds_e = bilin(tabs.ds_e, ia, wa, i3, w3)
        ds_aa = bilin(tabs.ds_aa, ia, wa, i3, w3)
        ds_ee = bilin(tabs.ds_ee, ia, wa, i3, w3)
    else:
        # slopes of the multilinear interpolant; second derivatives vanish inside cells
        cxd_a, cxd_e = bilin_slopes(el[T.EX], tabs.alpha, tabs.dh1, ia, wa, ie, we)
        czd_a, czd_e = bilin_slopes(el[T.EZ], tabs.alpha, tabs.dh1, ia, wa, ie, we)
        cmd_a, cmd_e = bilin_slopes(el[T.EM], tabs.alpha, tabs.dh1, ia, wa, ie, we)
        cx0_a, _ = bilin_slopes(el[T.EX], tabs.alpha, tabs.dh1, ia, wa, ie0, we0)
        cz0_a, _ = bilin_slopes(el[T.EZ], tabs.alpha, tabs.dh1, ia, wa, ie0, we0)
        cm0_a, _ = bilin_slopes(el[T.EM], tabs.alpha, tabs.dh1, ia, wa, ie0, we0)
        g = tabs.alpha
        lx_a, lz_a, lm_a = slope1(at[T.LEF_X], g, ia), slope1(at[T.LEF_Z], g, ia), slope1(at[T.LEF_M], g, ia)
        qx_a = slope1(at[T.XQ], g, ia) + slope1(at[T.DXQ_LEF], g, ia)
        qz_a = slope1(at[T.ZQ], g, ia) + slope1(at[T.DZQ_LEF], g, ia)
        qm_a = slope1(at[T.MQ], g, ia) + slope1(at[T.DMQ_LEF], g, ia)
        dcm_a = slope1(at[T.DCM], g, ia)
        eta_e = slope1(tabs.eta_el, tabs.dh1, ie) if use_eta_el else 0.0
        ds_a, ds_e = bilin_slopes(tabs.ds, tabs.alpha, tabs.dh3, ia, wa, i3, w3)
        cxd_aa = czd_aa = cmd_aa = cx0_aa = cz0_aa = cm0_aa = 0.0
        cxd_ee = czd_ee = cmd_ee = 0.0
        lx_aa = lz_aa = lm_aa = qx_aa = qz_aa = qm_aa = dcm_aa = 0.0
        eta_ee = ds_aa = ds_ee = 0.0

    cx_a = cxd_a + lx_a - cx0_a + qhat * qx_a
    cz_a = czd_a + lz_a - cz0_a + qhat * qz_a
    cm_a = cz_a * cg_arm + eta_el * cmd_a + lm_a - cm0_a + qhat * qm_a + dcm_a + ds_a
    cx_aa = cxd_aa + lx_aa - cx0_aa + qhat * qx_aa
    cz_aa = czd_aa + lz_aa - cz0_aa + qhat * qz_aa
    cm_aa = cz_aa * cg_arm + eta_el * cmd_aa + lm_aa - cm0_aa + qhat * qm_aa + dcm_aa + ds_aa
    cm_e = czd_e * cg_arm + eta_el * cmd_e + eta_e * cmd + ds_e
    cm_ee = czd_ee * cg_arm + eta_el * cmd_ee + 2.0 * eta_e * cmd_e + eta_ee * cmd + ds_ee
    out[CX_A] = cx_a * _D
    out[CZ_A] = cz_a * _D
    out[CM_A] = cm_a * _D
    out[CX_E] = cxd_e * _D
    out[CZ_E] = czd_e * _D
    out[CM_E] = cm_e * _D
    out[CX_AA] = cx_aa * _D2
    out[CZ_AA] = cz_aa * _D2
    out[CM_AA] = cm_aa * _D2
    out[CX_EE] = cxd_ee * _D2
    out[CZ_EE] = czd_ee * _D2
    out[CM_EE] = cm_ee * _D2

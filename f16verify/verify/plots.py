"""Figures of the verification report (matplotlib's object API, deterministic SVG text).

No pyplot and no global settings: every figure is a ``matplotlib.figure.Figure`` drawn and
saved inside :func:`style` (a ``matplotlib.rc_context``), so importing this module changes
nothing and other users of matplotlib in the process keep their settings.
"""
from __future__ import annotations

import io
import math
from contextlib import contextmanager

import numpy as np

from ..fcs.loops import loop
from ..plant.actuators import ELEVATOR, THROTTLE
from .units import OUTPUT_DISPLAY, display_unit

STYLE = {"svg.hashsalt": "f16verify", "svg.fonttype": "none", "font.size": 8, "axes.grid": True, "grid.alpha": 0.3,
         "lines.linewidth": 1.1, "figure.dpi": 100, "axes.titlesize": 9, "legend.fontsize": 7}



@contextmanager
def style():
    """The report's figure settings for the figures drawn and saved inside the block."""
    import matplotlib

    with matplotlib.rc_context(STYLE):
        yield


def figure(nrows: int, ncols: int, **kwargs):
    """A new ``Figure`` and its axes (as ``Figure.subplots``); call inside :func:`style`."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=kwargs.pop("figsize", None))
    return fig, fig.subplots(nrows, ncols, **kwargs)


def to_svg(fig) -> str:
    """The figure as inline SVG text (no XML prolog, no date: the same figure gives the same bytes)."""
    buf = io.StringIO()
    with style():
        fig.savefig(buf, format="svg", bbox_inches="tight", metadata={"Date": None, "Creator": "f16verify"})
    text = buf.getvalue()
    return text[text.index("<svg"):]  # inline: drop the XML prolog and doctype


def _scaled(name, values):
    unit, scale = display_unit(name) if name in OUTPUT_DISPLAY else ("", 1.0)
    return values * scale, unit


def simulation_figure(result, title: str) -> str:
    """Command vs reference model vs plant per loop; pseudo-controls; actuators with their limits."""
    with style():
        return _simulation_figure(result, title)


def _simulation_figure(result, title: str) -> str:
    loops = result.meta["loops"]
    t = result.t
    n = len(loops) + 2 + (1 if "V1" in loops else 0)
    fig, axes = figure(n, 1, figsize=(7.0, 1.7 * n), sharex=True)
    k = 0
    for lid in loops:
        out = loop(lid).output
        ax = axes[k]
        y, unit = _scaled(out, result[out])
        ax.plot(t, _scaled(out, result[f"{lid}.cmd"])[0], "k--", label=f"{out} cmd")
        ax.plot(t, _scaled(out, result[f"{lid}.rm"])[0], color="tab:orange", label=f"{out} RM")
        ax.plot(t, y, color="tab:blue", label=f"{out} plant")
        ax.set_ylabel(f"{out} [{unit}]" if unit else out)
        ax.set_title(f"{lid}: command, reference model, plant", loc="left")
        ax.legend(loc="best", ncol=3)
        k += 1
    ax = axes[k]
    for lid in loops:
        if lid == "V1":
            continue
        ax.plot(t, result[f"{lid}.nu_rm"], label=f"{lid} nu_RM")
        ax.plot(t, result[f"{lid}.nu"], label=f"{lid} nu")
        ax.plot(t, result[f"{lid}.nu_hedge"], label=f"{lid} nu_h")
    ax.set_title("pseudo-controls (SI units)", loc="left")
    ax.legend(loc="best", ncol=3)
    k += 1
    ax = axes[k]
    ax.plot(t, np.degrees(result["de_cmd"]), "k--", label="eta cmd")
    ax.plot(t, np.degrees(result["de"]), color="tab:blue", label="eta")
    ax.plot(t, np.degrees(result["de_dot"]) / 10.0, color="tab:green", label="eta rate / 10")
    for lim in (ELEVATOR.u_min, ELEVATOR.u_max):
        ax.axhline(math.degrees(lim), color="tab:red", lw=0.8, ls=":")
    for lim in (ELEVATOR.rate_min, ELEVATOR.rate_max):
        ax.axhline(math.degrees(lim) / 10.0, color="tab:green", lw=0.8, ls=":")
    ax.set_ylim(-30, 30)
    ax.set_ylabel("[deg], [deg/s]/10")
    ax.set_title("elevator: position and rate with limits (dotted)", loc="left")
    ax.legend(loc="best", ncol=3)
    k += 1
    if "V1" in loops:
        ax = axes[k]
        ax.plot(t, result["dth_cmd"], "k--", label="throttle cmd")
        ax.plot(t, result["dth"], color="tab:blue", label="throttle")
        ax.plot(t, result["dth_dot"], color="tab:green", label="throttle rate [1/s]")
        for lim in (THROTTLE.u_min, THROTTLE.u_max, THROTTLE.rate_min, THROTTLE.rate_max):
            ax.axhline(lim, color="tab:red", lw=0.8, ls=":")
        ax.set_ylim(-0.5, 1.5)
        ax.set_title("throttle: position and rate with limits (dotted)", loc="left")
        ax.legend(loc="best", ncol=3)
    axes[-1].set_xlabel("t [s]")
    fig.suptitle(title, fontsize=9)
    return to_svg(fig)


def inversion_figure(results: dict, title: str) -> str:
    """Pseudo-control vs achieved derivative and |inversion error| (log scale) for each run."""
    with style():
        return _inversion_figure(results, title)


def _inversion_figure(results: dict, title: str) -> str:
    fig, axes = figure(2, 1, figsize=(7.0, 4.2), sharex=True)
    for name, r in results.items():
        axes[0].plot(r.t, r["nu"], label=f"{name}: nu")
        axes[0].plot(r.t, r["achieved"], ls="--", label=f"{name}: achieved y^(r)")
        err = np.abs(r["error"])
        axes[1].semilogy(r.t, np.where(err > 0, err, np.nan), label=name)
    axes[0].set_title("prescribed pseudo-control and achieved output derivative (SI)", loc="left")
    axes[0].legend(loc="best", ncol=2)
    axes[1].set_title("|inversion error| = |nu - y^(r)|", loc="left")
    axes[1].legend(loc="best")
    axes[1].set_xlabel("t [s]")
    fig.suptitle(title, fontsize=9)
    return to_svg(fig)


def actuator_figure(results: dict, title: str) -> str:
    """Command, position and rate with the Table 1 limits; one column per run (own units)."""
    with style():
        return _actuator_figure(results, title)


def _actuator_figure(results: dict, title: str) -> str:
    n = len(results)
    fig, axes = figure(2, n, figsize=(7.0 if n == 1 else 3.6 * n, 3.8), sharex="col", squeeze=False)
    for col, (name, r) in enumerate(results.items()):
        act = ELEVATOR if r.meta["actuator"] == "elevator" else THROTTLE
        scale, unit = (math.degrees(1.0), "deg") if act is ELEVATOR else (1.0, "-")
        top, bottom = axes[0][col], axes[1][col]
        top.plot(r.t, r["cmd"] * scale, "k--", label="command")
        top.plot(r.t, r["position"] * scale, color="tab:blue", label="position")
        bottom.plot(r.t, r["rate"] * scale, color="tab:green", label="rate")
        for lim in (act.u_min, act.u_max):
            top.axhline(lim * scale, color="tab:red", lw=0.8, ls=":")
        for lim in (act.rate_min, act.rate_max):
            bottom.axhline(lim * scale, color="tab:red", lw=0.8, ls=":")
        top.set_title(f"{name} ({act.name})", loc="left")
        top.set_ylabel(f"position [{unit}]")
        bottom.set_ylabel(f"rate [{unit}/s]")
        bottom.set_xlabel("t [s]")
        top.legend(loc="best")
    fig.suptitle(title, fontsize=9)
    return to_svg(fig)

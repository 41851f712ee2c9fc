"""Figures of the parameter space maps (thesis Fig. 33 redrawn: q1 in the Kp-Ki plane).

matplotlib's object API with the SVG/Agg canvases is used directly, so no global backend is
selected (the report may use pyplot with its own settings).
"""
from __future__ import annotations

import io
from pathlib import Path

import numpy as np

from ..errors import UsageError
from .parameter_space import RegionMap

_STYLE = {"rrb": ("tab:blue", "RRB"), "crb": ("tab:red", "CRB"), "irb": ("tab:green", "IRB")}


def _tex(name: str) -> str:
    head, tail = name[0], name[1:]
    return f"${head}_{{{tail.upper()}}}$" if tail else f"${head}$"


def plot_region(region: RegionMap, title: str | None = None):
    """A matplotlib ``Figure`` of ``region``: admissible cells shaded, root boundaries (solid
    where they delimit the admissible set, dotted elsewhere), the design point and its margin."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(6.4, 4.8))
    ax = fig.add_subplot(1, 1, 1)
    xs, ys = region.grid
    if np.any(region.mask):
        ax.contourf(xs, ys, region.mask.astype(float), levels=[0.5, 1.5], colors=["0.78"])
    seen = set()
    for c in region.curves:
        color, name = _STYLE[c.kind]
        pts = c.points
        ax.plot(pts[:, 0], pts[:, 1], ls=":", lw=0.8, color=color, alpha=0.6)
        active = np.where(c.active[:, None], pts, np.nan)
        label = None if c.kind in seen or not np.any(c.active) else name
        if label:
            seen.add(c.kind)
        ax.plot(active[:, 0], active[:, 1], lw=1.8, color=color, label=label)
    d = region.design_point
    margin = f", margin {region.margin:.3g}" if np.isfinite(region.margin) else ""
    ax.plot([d[0]], [d[1]], marker="o", ms=6, color="black", ls="none",
            label=f"design point ({region.params[0]} = {d[0]:g}, {region.params[1]} = {d[1]:g}){margin}")
    if region.nearest[1] is not None:
        n = region.nearest[1]
        ax.plot([d[0], n[0]], [d[1], n[1]], color="black", lw=0.8, ls="--")
    ax.set_xlim(*region.window[0])
    ax.set_ylim(*region.window[1])
    ax.set_xlabel(_tex(region.params[0]))
    ax.set_ylabel(_tex(region.params[1]))
    ax.grid(True, lw=0.3, alpha=0.5)
    ax.set_title(title or f"Γ-admissible region (Γ: {region.boundary})", fontsize=10)
    ax.legend(loc="best", fontsize=8)
    fig.tight_layout()
    return fig


def figure_svg(fig) -> str:
    """SVG text of a figure (for inline embedding); deterministic: fixed id salt, no date."""
    import matplotlib
    from matplotlib.backends.backend_svg import FigureCanvasSVG

    buf = io.StringIO()
    with matplotlib.rc_context({"svg.hashsalt": "f16verify"}):
        FigureCanvasSVG(fig).print_svg(buf, metadata={"Date": None})
    return buf.getvalue()


def _plot_suffix(path: str | Path) -> str:
    suffix = Path(path).suffix.lower()
    if suffix not in (".svg", ".png"):
        raise UsageError(f"plot file must end in .svg or .png, not {Path(path).name!r}")
    return suffix


def save_figure(fig, path: str | Path, svg: str | None = None) -> None:
    """Write ``fig`` as SVG or PNG, chosen by the file suffix (``svg``: its SVG text, if already made)."""
    if _plot_suffix(path) == ".svg":
        Path(path).write_text(svg if svg is not None else figure_svg(fig))
    else:
        from matplotlib.backends.backend_agg import FigureCanvasAgg

        FigureCanvasAgg(fig)
        fig.savefig(str(path), format="png", dpi=150)


def region_figure(loop_id: str = "q1", boundary: str = "imag", path: str | Path | None = None, *,
                  params=None, region: RegionMap | None = None, **region_kw) -> str:
    """Redraw of Fig. 33 for any loop/Γ: returns SVG text, optionally writes ``path`` (.svg/.png).

    ``params`` and ``region_kw`` are passed to :func:`.loop_regions.loop_region`; a ``region``
    already mapped by the caller is drawn as it is.
    """
    from .loop_regions import loop_region

    if path is not None:
        _plot_suffix(path)  # before the mapping, not after it
    if region is None:
        region = loop_region(loop_id, boundary, params, **region_kw)
    fig = plot_region(region, f"{loop_id}: Γ-admissible region ({region.boundary}); cf. thesis Fig. 33")
    svg = figure_svg(fig)
    if path is not None:
        save_figure(fig, path, svg)
    return svg

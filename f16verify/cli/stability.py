"""The ``stability`` command: pole tables (published vs computed) and Γ-region summaries.

``register(app)`` adds the command to the main Typer app.  Only typer is imported here; the
analysis (python-control, scipy) is imported when the command runs.

Examples::

    f16verify stability --loop alpha2
    f16verify stability --loop all --json
    f16verify stability --loop q1 --boundary hyperbola:1,0.5 --plot fig33.svg
    f16verify stability --loop V1 --actuator-w0 2,3,4          # region intersected over w0
    f16verify stability --loop gamma3 --gains Kp1=20,Ki1=1,Kp2=100,Ki2=5,Kp3=50 --rm 8,12,6

gamma3 and nz2 (no gains in the thesis) are analysed with the designed gains of
``data/designed_gains.json``; ``--gains`` and ``--rm`` override any loop's gains and reference
model.  Usage errors print one line on stderr and exit with code 2.

The command parses, asks :func:`f16verify.analysis.cache.stability_results` (the memo, else the
analysis) and prints.  A call the memo answers imports neither the analysis nor python-control.
"""
from __future__ import annotations

import json
import sys
from typing import Optional

import typer

from ..errors import F16VerifyError
from .exits import fail

SYNTAX_GAINS = "NAME=VALUE[,NAME=VALUE...]"


def _parse_gains(text: Optional[str]) -> Optional[dict]:
    if not text:
        return None
    out = {}
    for part in text.split(","):
        name, sep, value = part.partition("=")
        try:
            if not sep or not name.strip():
                raise ValueError
            out[name.strip()] = float(value)
        except ValueError:
            fail(f"malformed --gains {text!r}; expected {SYNTAX_GAINS}, e.g. Kp=5,Ki=1")
    return out


def _parse_floats(text: Optional[str], option: str) -> Optional[list]:
    if not text:
        return None
    try:
        return [float(v) for v in text.split(",")]
    except ValueError:
        fail(f"malformed {option} {text!r}; expected comma-separated numbers")


def _rows(result: dict) -> list[list[str]]:
    from ..analysis.pole_tables import as_complex, fmt_list

    rows = []
    for s in result["situations"]:
        pub = s["published"]
        ok = "-" if s["agrees"] is None else ("yes" if s["agrees"] else "NO")
        for kind in ("zeros", "poles"):
            rows.append([s["name"] if kind == "zeros" else "", s["variant"] if kind == "zeros" else "", kind,
                         fmt_list(as_complex(s[kind])), fmt_list(as_complex(pub[kind])) if pub else "-",
                         ok if kind == "zeros" else "",
                         (f"{s['max_abs_error']:.3f}" if s["max_abs_error"] is not None else "-") if kind == "zeros" else ""])
        rows.append(["", "", "note", s["note"] or "-", "", "", ""])
    return rows


def _region_lines(region: Optional[dict]) -> list[str]:
    if region is None:
        return []
    p, d = region["params"], region["design_point"]
    margin = "n/a" if region["margin"] is None else f"{region['margin']:.4g}"
    lines = [f"region (Γ: {region['boundary']}, plane {p[0]}-{p[1]}): design point ({p[0]} = {d[0]:g}, {p[1]} = {d[1]:g}) "
             f"{'INSIDE' if region['inside'] else 'OUTSIDE'}, margin {margin} (nearest: {region['nearest_boundary']})"]
    for kind in ("rrb", "irb"):
        items = [f"{r['coefficients'][0]:.4g} + {r['coefficients'][1]:.4g} {p[0]} + {r['coefficients'][2]:.4g} {p[1]} = 0"
                 f" (s0 = {r['s0']}, admissible side {r['admissible_side']})" if kind == "rrb" else
                 f"{r['coefficients'][0]:.4g} + {r['coefficients'][1]:.4g} {p[0]} + {r['coefficients'][2]:.4g} {p[1]} = 0"
                 for r in region[kind] if r["active"]]
        items = list(dict.fromkeys(items))  # identical lines of several models once
        lines.append(f"  {kind.upper()}: " + ("; ".join(items) if items else "none"))
    lines.append(f"  CRB: {len(region['crb_segments'])} curve(s), {len(region['crb'])} points in the window "
                 f"{[[round(v, 3) for v in w] for w in region['window']]}")
    lines.append(f"  cells: {region['cells']} ({region['admissible_cells']} admissible, "
                 f"{region['inconsistent_cells']} inconsistent)")
    return lines


def _print_text(result: dict) -> None:
    gains = ", ".join(f"{k} = {v:g}" for k, v in result["gains"].items())
    head = (f"{result['loop']}: RD-{result['relative_degree']}, "
            f"{'Table ' + str(result['table']) if result['table'] else 'no table'}, gains {gains}, "
            f"actuator {result['actuator']}")
    header = ["situation", "variant", "", "computed", "published", "agrees", "max err"]
    rows = _rows(result)
    if sys.stdout.isatty():
        from rich.console import Console
        from rich.table import Table

        table = Table(title=head, show_lines=False)
        for h in header:
            table.add_column(h, overflow="fold")
        for r in rows:
            table.add_row(*r)
        console = Console()
        console.print(table)
        for line in _region_lines(result["region"]):
            console.print(line, highlight=False)
        return
    typer.echo(head)
    widths = [max(len(h), *(len(r[i]) for r in rows if r[2] != "note")) for i, h in enumerate(header)]
    typer.echo("  ".join(h.ljust(w) for h, w in zip(header, widths)).rstrip())
    for r in rows:
        if r[2] == "note":
            typer.echo(" " * (widths[0] + widths[1] + 4) + "note: " + r[3])
        else:
            typer.echo("  ".join(c.ljust(w) for c, w in zip(r, widths)).rstrip())
    for line in _region_lines(result["region"]):
        typer.echo(line)


def register(app: typer.Typer) -> None:
    """Add ``stability`` to ``app``."""

    @app.command("stability")
    def stability(
        loop: str = typer.Option(..., "--loop", help="loop id (q1, V1, theta1, theta2, alpha1, alpha2, gamma1, "
                                                      "gamma2, gamma3, nz1, nz2) or 'all'"),
        boundary: str = typer.Option("imag", "--boundary", help="Γ: imag | shifted:SIGMA | hyperbola:SIGMA,ZETA | "
                                                                "circle:RADIUS | sector:ZETA (join with '+')"),
        params: Optional[str] = typer.Option(None, "--params", help="two gains of the parameter plane, e.g. Kp,Ki "
                                                                    "(default Kp,Ki for RD-1, Kp1,Kp2 otherwise)"),
        plot: Optional[str] = typer.Option(None, "--plot", help="write the region figure (FILE.svg or FILE.png)"),
        as_json: bool = typer.Option(False, "--json", help="print one JSON object (a list for --loop all)"),
        gains: Optional[str] = typer.Option(None, "--gains", help=f"override gains: {SYNTAX_GAINS} "
                                                                  "(default: Tables 3-11, designed for gamma3/nz2)"),
        rm: Optional[str] = typer.Option(None, "--rm", help="reference-model coefficients a0,a1,.. "
                                                            "(default: the loop's)"),
        rd2_integrator: str = typer.Option("de", "--rd2-integrator", help="RD-2 controller mapped in the region: "
                                                                          "de (integrator on e', tables) | e (Fig. 40)"),
        actuator_w0: Optional[str] = typer.Option(None, "--actuator-w0", help="intersect the region over these "
                                                                               "actuator w0 values [rad/s], e.g. 15,20,25"),
        no_region: bool = typer.Option(False, "--no-region", help="pole table only"),
    ) -> None:
        """Pole/zero tables of the loop(s) beside Tables 3-11 and the parameter-space region."""
        from ..analysis.cache import stability_results
        from ..fcs.loops import LOOP_IDS

        if loop != "all" and loop not in LOOP_IDS:
            fail(f"unknown loop {loop!r}; valid: {', '.join(LOOP_IDS)}, all")
        g = _parse_gains(gains)
        rm_c = _parse_floats(rm, "--rm")
        w0s = _parse_floats(actuator_w0, "--actuator-w0")
        if loop == "all" and (g or rm_c or plot):
            fail("--gains, --rm and --plot need a single --loop")
        if plot and not plot.lower().endswith((".svg", ".png")):
            fail(f"--plot file must end in .svg or .png, not {plot!r}")

        try:
            results = stability_results(LOOP_IDS if loop == "all" else [loop], boundary, params, g, rm_c,
                                        rd2_integrator, w0s, no_region, plot)
        except F16VerifyError as exc:
            fail(str(exc))
        if as_json:
            typer.echo(json.dumps(results if loop == "all" else results[0]))
            return
        for res in results:
            _print_text(res)
            typer.echo("")
        if plot:
            typer.echo(f"region figure written to {plot}")

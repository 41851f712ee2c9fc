"""The ``f16verify`` command line: thin — it parses, calls the package and prints.

Exit codes: 0 success (every required check passes), 1 a check failed, 2 usage or input error.
Expected errors print one line on stderr, never a traceback.  The commands ``trim``, ``list``,
``run``, ``run-all`` and ``report`` are here, ``stability`` in :mod:`.stability`, ``envelope`` in
:mod:`.envelope`.
"""
from __future__ import annotations

import json
import math
import os
import sys
from pathlib import Path
from typing import Optional

import typer

from ..errors import F16VerifyError
from . import campaign, envelope, stability
from .exits import fail

app = typer.Typer(add_completion=False, no_args_is_help=True, pretty_exceptions_enable=False,
                  help="Verify NDI control of the F-16 pitch dynamics (Leitão 2008) and write the evidence as a report.")


@app.callback()
def _root() -> None:
    """f16verify: plant, NDI loops, stability analysis and verification report."""


@app.command()
def trim(speed: Optional[float] = typer.Option(None, help="true airspeed in m/s (default 150, the thesis' A-08)"),
         altitude: Optional[float] = typer.Option(None, help="altitude in m (default 5000, the thesis' A-08)"),
         gamma: float = typer.Option(0.0, help="flight-path angle in deg"),
         variant: str = typer.Option("sonneveldt", help="aerodynamic data variant: sonneveldt | russell"),
         as_json: bool = typer.Option(False, "--json", help="print one JSON object")) -> None:
    """Trim the aircraft in wings-level flight and print the trim point and its modes."""
    from ..plant import A08, F16, linearise, longitudinal_modes
    from ..plant import trim as trim_fn
    from ..plant.trim import trim_nz

    speed = A08.speed if speed is None else speed
    altitude = A08.altitude if altitude is None else altitude
    try:
        aircraft = F16(variant=variant)
        tp = trim_fn(aircraft, speed, altitude, math.radians(gamma))
        modes = longitudinal_modes(linearise(aircraft, tp))
    except (F16VerifyError, ValueError) as exc:
        fail(str(exc))
    out = {
        "speed_mps": speed, "altitude_m": altitude, "gamma_deg": gamma, "variant": variant,
        "alpha_deg": math.degrees(tp.alpha), "elevator_deg": math.degrees(tp.elevator), "throttle": tp.throttle,
        "theta_deg": math.degrees(tp.alpha + tp.gamma), "nz": trim_nz(aircraft, tp), "residual": tp.residual,
        "modes": [{"name": m.name, "wn_rad_s": m.wn, "zeta": m.zeta,
                   "poles": [[p.real, p.imag] for p in m.poles]} for m in modes],
    }
    if as_json:
        typer.echo(json.dumps(out))
        return
    typer.echo(f"trim at V = {speed:g} m/s, h = {altitude:g} m, gamma = {gamma:g} deg ({variant} data)")
    typer.echo(f"  alpha    = {out['alpha_deg']:.4f} deg")
    typer.echo(f"  elevator = {out['elevator_deg']:.4f} deg")
    typer.echo(f"  throttle = {out['throttle']:.4f}")
    typer.echo(f"  n_z      = {out['nz']:.6f}   residual {tp.residual:.2e}")
    for m in out["modes"]:
        typer.echo(f"  {m['name']:<13} wn = {m['wn_rad_s']:.4f} rad/s  zeta = {m['zeta']:.4f}")


def _quiet() -> bool:
    """Plain line output in CI or when stdout is not a terminal (notes/libraries.md)."""
    return bool(os.environ.get("CI")) or not sys.stdout.isatty()


def _run_and_report(paths, out: Path, pdf: bool, jobs: int, member=None) -> None:
    """Run cases, write the report, print the summary and exit with 0 (all pass), 1 (a FAIL) or 2."""
    import datetime as dt
    import time

    from ..report.writer import write_report
    from ..verify.suite import build_document, run_cases

    started = dt.datetime.now(dt.timezone.utc)
    t0 = time.perf_counter()
    if _quiet():
        def progress(rec, done, total):
            typer.echo(f"[{done}/{total}] {rec['id']:<14} {rec['verdict']:<9} {rec.get('wall_time_s', 0):6.2f} s"
                       + (f"  ({rec['reason']})" if rec.get("reason") else ""))
        records, errors = run_cases(paths, out, jobs, progress, member)
    else:
        from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

        with Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn()) as bar:
            task = bar.add_task("running cases", total=len(paths))

            def progress(rec, done, total):
                bar.update(task, completed=done, description=f"{rec['id']} {rec['verdict']}")
            records, errors = run_cases(paths, out, jobs, progress, member)
    if len(errors) == len(paths):  # no case could even be run: keep the report already in `out`
        for line in errors:
            typer.echo(f"error: {line}", err=True)
        raise typer.Exit(2)
    doc = build_document(records, started, time.perf_counter() - t0)
    written = write_report(doc, out, pdf=pdf)
    s = doc["summary"]
    typer.echo(f"{s['cases']} cases, {s['checks']} checks: {s['PASS']} PASS, {s['FAIL']} FAIL, "
               f"{s['DEVIATION']} DEVIATION, {s['INFO']} INFO -> {s['verdict']}")
    for name, path in written.items():
        typer.echo(f"  {name}: {path}")
    for line in errors:
        typer.echo(f"error: {line}", err=True)
    if errors:
        raise typer.Exit(2)
    raise typer.Exit(0 if s["verdict"] == "PASS" else 1)


@app.command("list")
def list_cases(folder: Optional[Path] = typer.Option(None, help="case folder (default: the shipped cases/)")) -> None:
    """List the verification cases with their requirement ids."""
    from ..verify.cases import discover, load_case

    for path in discover(folder):
        try:
            c = load_case(path)
            typer.echo(f"{c.id:<14} {c.kind:<11} {c.title}  [{', '.join(c.requirements)}]")
        except F16VerifyError as exc:
            typer.echo(f"{path.stem:<14} INVALID     {exc}")


@app.command()
def run(cases: list[str] = typer.Argument(..., help="case ids or paths to case files"),
        out: Path = typer.Option(Path("reports/run"), help="output folder (not run-all's, so that one case "
                                                           "does not replace the full report)"),
        pdf: bool = typer.Option(False, "--pdf/--no-pdf", help="also write report.pdf (needs the 'pdf' extra)"),
        jobs: int = typer.Option(1, min=1, help="parallel worker processes"),
        member: Optional[int] = typer.Option(None, "--member", min=0,
                                             help="fly campaign member K of the case's [uncertainty] instead"),
        seed: int = typer.Option(0, "--seed", min=0, help="the campaign's seed (with --member)"),
        params: Optional[str] = typer.Option(None, "--params", help="fly the case with these [uncertainty] values, "
                                                                    "NAME=VALUE,... (e.g. a reported worst case)")) -> None:
    """Run the given cases (or one campaign member of each) and write their report."""
    from ..verify.cases import load_case, resolve

    if member is not None and params is not None:
        fail("--member and --params exclude each other")
    try:
        paths = [resolve(c) for c in cases]
        if member is not None or params is not None:
            for p in paths:
                case = load_case(p)
                if case.uncertainty is None:
                    fail(f"{p}: the case has no [uncertainty] table: no members to fly")
                if params is not None:
                    from ..verify.campaign import parse_values

                    parse_values(case, params)  # validated here, before anything runs
    except F16VerifyError as exc:
        fail(str(exc))
    which = None if member is None else (seed, member)
    _run_and_report(paths, out, pdf, jobs, which if params is None else ("values", params))


@app.command("run-all")
def run_all(out: Path = typer.Option(Path("reports/latest"), help="output folder"),
            pdf: bool = typer.Option(True, "--pdf/--no-pdf", help="also write report.pdf (needs the 'pdf' extra)"),
            jobs: int = typer.Option(0, min=0, help="parallel worker processes (0: up to 2)"),
            folder: Optional[Path] = typer.Option(None, help="case folder (default: the shipped cases/)")) -> None:
    """Run every verification case and write the HTML/PDF/JUnit/JSON report."""
    from ..verify.cases import discover
    from ..verify.suite import default_jobs

    paths = discover(folder)
    if not paths:
        fail(f"no case files (*.toml) in {folder or 'the shipped cases/ folder'}")
    _run_and_report(paths, out, pdf, jobs or default_jobs())


@app.command()
def report(results_json: Path = typer.Argument(..., help="results.json of an earlier run"),
           out: Optional[Path] = typer.Option(None, help="output folder (default: next to results.json)"),
           pdf: bool = typer.Option(False, "--pdf/--no-pdf")) -> None:
    """Re-render the report from results.json without re-running anything."""
    from ..report.writer import rerender

    try:  # rerender reads regular files only (a FIFO or a device is refused, never waited on)
        written = rerender(results_json, out, pdf=pdf)
    except F16VerifyError as exc:  # it names the file and the problem
        fail(str(exc))
    except (ValueError, KeyError) as exc:
        fail(f"{results_json}: not a results document: {exc}")
    for name, path in written.items():
        typer.echo(f"  {name}: {path}")


stability.register(app)
envelope.register(app)
campaign.register(app)


def main() -> None:
    """Console entry point: usage errors and expected failures as one line on stderr, exit 2."""
    from .._jit import configure_kernels

    configure_kernels(prune=True)  # the compiled-kernel cache of this version; older versions tidied
    try:
        code = app(standalone_mode=False)
    except F16VerifyError as exc:  # anything a command did not translate itself
        typer.echo(f"error: {exc}", err=True)
        sys.exit(2)
    except Exception as exc:
        # click's usage errors (unknown option or command, bad value); recognised by their
        # interface because typer >= 0.16 vendors click under another module name
        if callable(getattr(exc, "format_message", None)) and getattr(exc, "exit_code", None) == 2:
            typer.echo(f"error: {exc.format_message()}", err=True)
            sys.exit(2)
        if type(exc).__name__ == "Abort":
            typer.echo("aborted", err=True)
            sys.exit(130)
        if os.environ.get("F16VERIFY_TRACEBACK") == "1":
            raise
        # a defect of the tool, not of the input: still one line (the cases record their own failures)
        typer.echo(f"error: internal error: {type(exc).__name__}: {exc} (F16VERIFY_TRACEBACK=1 shows where)",
                   err=True)
        sys.exit(2)
    sys.exit(code if isinstance(code, int) else 0)

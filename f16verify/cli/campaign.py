"""The ``campaign`` command: seeded Monte Carlo over a case's ``[uncertainty]`` (issue 12, first part).

Examples::

    f16verify campaign S5-1-MC --samples 200 --seed 7            # pass rates with 95 % intervals
    f16verify campaign S5-1-MC --samples 200 --seed 7 --json     # one JSON object
    f16verify run S5-1-MC --member 13 --seed 7                   # fly member 13 alone, with its report

Exit codes: 0 every required pass rate's lower bound reaches the case's target, 1 one does not,
2 a usage or input error (one line on stderr).
"""
from __future__ import annotations

import json
from typing import Optional

import typer

from ..errors import F16VerifyError
from ..schema import to_json_value
from . import text
from .exits import fail


def _print(result: dict) -> None:
    if result.get("interrupted"):
        text.echo(f"interrupted: {result['samples']} of {result['samples_planned']} members finished; "
                   "the rates below are theirs")
    text.echo(f"campaign {result['case']}: {result['samples']} members, seed {result['seed']}, target pass rate "
               f"{result['pass_rate_target']:g} (lower bound of the {100 * result['confidence']:g} % "
               "Clopper-Pearson interval)")
    for p in result["parameters"]:
        text.echo(f"  {p}")
    for c in result["checks"]:
        if c["pass_rate"] is None:
            continue
        lo, hi = c["ci"]
        text.echo(f"  {'PASS' if c['passed'] else 'FAIL'}  {100 * c['pass_rate']:5.1f} % [{100 * lo:5.1f}, "
                   f"{100 * hi:5.1f}]  {c['requirement']}: {c['name']}  (worst: member {c['worst_member']})")
    failed = [m for m in result["members"] if not m["passed"]]
    text.echo(f"  {len(failed)} of {result['samples']} members fail a check")
    for m in failed[:10]:
        params = ", ".join(f"{k} = {v:.4g}" for k, v in m["params"].items())
        reason = m["reason"] if len(m["reason"]) <= 100 else m["reason"][:97] + "..."
        text.echo(f"    member {m['k']} ({params})")
        text.echo(f"      {reason}")
    if len(failed) > 10:
        text.echo(f"    ... {len(failed) - 10} more (--json lists every member with its reason)")
    w = result.get("worst_case")
    if w:
        params = ",".join(f"{k}={v:.6g}" for k, v in w["params"].items())
        text.echo(f"  worst case after {w['evaluations']} evaluations (smallest relative margin {w['margin']:.3g}): "
                   f"{params}")
        for c in w["checks"]:
            text.echo(f"    {c['verdict']:<5} margin {c['margin']:+.3g}  {c['requirement']}: {c['name']}")
        typer.echo(f"    fly it again: f16verify run {result['case']} --params {params}")  # one line to copy
    text.echo(f"-> {'PASS' if result['passed'] else 'FAIL'}")


def _with_progress(work, total: int):
    """Run ``work(progress)`` with a progress bar on stderr when it is a terminal (else silently)."""
    import os
    import sys

    if os.environ.get("CI") or not sys.stderr.isatty():
        return work(None)
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    with Progress(TextColumn("members"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
                  console=Console(stderr=True), transient=True) as bar:
        task = bar.add_task("members", total=total)
        return work(lambda done, n: bar.update(task, completed=done, total=n))


def register(app: typer.Typer) -> None:
    """Add ``campaign`` to ``app``."""

    @app.command("campaign")
    def campaign(case: str = typer.Argument(..., help="case id or path to a case file with an uncertainty table"),
                 samples: Optional[int] = typer.Option(None, "--samples", min=1, max=100000,
                                                       help="members to fly, a count 1-100000 (default: the case's "
                                                            "uncertainty.samples)"),
                 seed: int = typer.Option(0, "--seed", min=0,
                                          help="seed of the members' random streams (an integer >= 0)"),
                 jobs: int = typer.Option(1, "--jobs", min=1, help="worker processes on this machine (a count)"),
                 scheduler: Optional[str] = typer.Option(None, "--scheduler",
                                                         help="address of a Dask scheduler, e.g. tcp://host:8786"),
                 workers: Optional[int] = typer.Option(None, "--workers", min=1, max=256,
                                                       help="start a Dask LocalCluster of N processes (1-256)"),
                 worst_case: bool = typer.Option(False, "--worst-case",
                                                 help="also search the bounds (differential evolution, seeded) for "
                                                      "the vector with the smallest check margin"),
                 maxiter: int = typer.Option(8, "--maxiter", min=1, max=1000,
                                             help="generations of the search (a count 1-1000)"),
                 popsize: int = typer.Option(5, "--popsize", min=2, max=100,
                                             help="population of the search per parameter (a count 2-100)"),
                 as_json: bool = typer.Option(False, "--json", help="print one JSON object")) -> None:
        """Fly the case's runs for N members drawn from its uncertainty table and give each check's
        pass rate with its 95 % Clopper-Pearson interval and the worst members."""
        from ..verify.campaign import run_campaign, worst_case_search
        from ..verify.cases import load_case, resolve

        try:
            c = load_case(resolve(case))
            if c.uncertainty is None:
                fail(f"case {c.id} has no [uncertainty] table: nothing to vary")
            if scheduler is not None and workers is not None:
                fail("--scheduler and --workers exclude each other")
            result = _with_progress(lambda progress: run_campaign(c, samples, seed, jobs, progress,
                                                                  scheduler=scheduler, workers=workers),
                                    samples or c.uncertainty.samples)
            if worst_case:
                result["worst_case"] = worst_case_search(c, seed, maxiter, popsize, jobs)
        except F16VerifyError as exc:
            fail(str(exc))
        if as_json:
            typer.echo(json.dumps(to_json_value(result), allow_nan=False))
        else:
            _print(result)
        raise typer.Exit(0 if result["passed"] else 1)

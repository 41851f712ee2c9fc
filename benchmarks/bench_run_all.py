"""Warm run-all time (issue 13: goal <= 30 s on 2 cores, HTML and PDF included), by phase and by case kind.

Run on demand:  python benchmarks/bench_run_all.py [--out DIR] [--no-pdf] [--jobs 2]

Runs ``f16verify run-all`` in a subprocess (the compiled kernels from the cache: run it once
before to time a warm run) and reports the wall and CPU time of the whole command, the HTML and
PDF phases (from the command's own phase lines), the cases' summed wall time by kind, the
campaign cases and the envelope maps, and the slowest cases.  The machine's load average is
printed with it: on a shared machine the figures vary by tens of per cent.

``--reference`` first times two fixed pieces of work (a pure-Python loop, and the q1+V1 flight of
``bench_simulation.py`` in a fresh process: 60 s at dt = 0.01 s), so that run-all times measured
on different machines, or on one machine at different times, can be compared.
"""
from __future__ import annotations

import argparse
import json
import os
import re
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

GOAL_S = 30.0


REFERENCE_FLIGHT = "q1+V1 60 s dt=0.01"  # the case of bench_simulation.py the reference quotes


def machine_reference() -> str:
    """One line: this machine's speed on a pure-Python loop, and on bench_simulation.py's q1+V1 flight
    (run in a fresh process, median of 7)."""
    t = time.perf_counter()
    s = 0
    for i in range(3_000_000):
        s += i * i
    loop = time.perf_counter() - t
    bench = Path(__file__).with_name("bench_simulation.py")
    out = subprocess.run([sys.executable, str(bench), "--repeat", "7"], capture_output=True, text=True, check=True)
    line = next(ln for ln in out.stdout.splitlines() if ln.startswith(REFERENCE_FLIGHT))
    flight = float(re.search(r"median\s+([\d.]+) ms", line).group(1)) / 1e3
    return (f"machine reference: 3e6-step Python loop {loop:.2f} s; {REFERENCE_FLIGHT} flight "
            f"{flight * 1e3:.1f} ms ({60.0 / flight:.0f} sim-s/wall-s)")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", type=Path, default=None, help="report folder (default: a temporary one)")
    ap.add_argument("--no-pdf", action="store_true")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--reference", action="store_true", help="time the machine-speed reference first")
    args = ap.parse_args()
    if args.reference:
        print(machine_reference())
    out = args.out or Path(tempfile.mkdtemp(prefix="bench-run-all-")) / "report"
    cmd = [sys.executable, "-m", "f16verify.cli", "run-all", "--out", str(out), "--jobs", str(args.jobs)]
    if args.no_pdf:
        cmd.append("--no-pdf")
    load = os.getloadavg()[0]
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True, env={**os.environ, "CI": "1"})
    wall = time.perf_counter() - t0
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    if proc.returncode not in (0, 1):
        sys.exit(f"run-all failed with exit code {proc.returncode}: {proc.stderr.strip()[-300:]}")
    phases = dict(re.findall(r"writing the (?:HTML|PDF) report \(([\w.]+)\): ([\d.]+) s", proc.stdout))
    doc = json.loads((out / "results.json").read_text())
    cases = doc["cases"]
    by_kind: dict[str, float] = {}
    for c in cases:
        by_kind[c["kind"]] = by_kind.get(c["kind"], 0.0) + c["wall_time_s"]
    campaign = sum(c["wall_time_s"] for c in cases if "campaign" in c)
    envelope = sum(c["wall_time_s"] for c in cases if c["id"].startswith("ENV-"))
    print(f"load average before the run: {load:.2f}")
    print(f"run-all{' --no-pdf' if args.no_pdf else ''} --jobs {args.jobs}: {wall:.1f} s wall, "
          f"{usage.ru_utime + usage.ru_stime:.1f} s CPU (goal {GOAL_S:.0f} s wall, HTML and PDF included)")
    print(f"  cases and document: {doc['wall_time_s']:.1f} s; " + ", ".join(f"{k} {float(v):.1f} s" for k, v in phases.items()))
    print("  summed case wall time by kind: " + ", ".join(f"{k} {v:.1f} s" for k, v in sorted(by_kind.items())))
    print(f"  campaign cases {campaign:.1f} s, envelope maps {envelope:.1f} s")
    for c in sorted(cases, key=lambda c: -c["wall_time_s"])[:8]:
        print(f"    {c['id']:<22} {c['kind']:<11} {c['wall_time_s']:6.2f} s")
    size = sum(p.stat().st_size for p in out.rglob("*") if p.is_file())
    print(f"  output: {size / 1e6:.1f} MB in {sum(1 for p in out.rglob('*') if p.is_file())} files ({out})")


if __name__ == "__main__":
    main()

"""Speed of the envelope map: one loop on the default grid (11 speeds x 7 altitudes), warm process.

Run on demand:  python benchmarks/bench_envelope.py [--repeat 5] [--loops nz1,alpha2,q1] [--jobs 1,2]

Reports per loop (median of ``--repeat`` maps, wall clock): the whole map, and per point the
linearisation alone (trim + compiled Jacobian + equilibrium check) and the margins.  The first
map of a process also pays the kernel loading; it is excluded (one warm-up map).
"""
from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from f16verify.analysis.envelope import DEFAULT_ALTITUDES, DEFAULT_SPEEDS, envelope_map
from f16verify.analysis.margins import loop_margins
from f16verify.analysis.real_loop import analyse_real_loop
from f16verify.sim import Scenario


def _median(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--loops", default="nz1,alpha2,q1,gamma3")
    ap.add_argument("--jobs", default="1,2")
    args = ap.parse_args()
    speeds = np.linspace(*DEFAULT_SPEEDS[:2], DEFAULT_SPEEDS[2])
    altitudes = np.linspace(*DEFAULT_ALTITUDES[:2], DEFAULT_ALTITUDES[2])
    for lid in args.loops.split(","):
        sc = Scenario(loops=(lid, "V1"), duration=1.0)
        envelope_map(sc, speeds, altitudes)  # warm-up
        for jobs in (int(j) for j in args.jobs.split(",")):
            t = _median(lambda: envelope_map(sc, speeds, altitudes, jobs=jobs), args.repeat)
            print(f"{lid:<7} map {len(speeds)}x{len(altitudes)} jobs={jobs}: {t:6.2f} s")
        lin = _median(lambda: analyse_real_loop(sc, margins=False, ideal=False), args.repeat * 4)
        rl = analyse_real_loop(sc, margins=False, ideal=False)
        mar = _median(lambda: loop_margins(rl.broken_at("elevator")), args.repeat * 4)
        print(f"{lid:<7} per point: linearisation {lin * 1e3:6.1f} ms, margins at the elevator {mar * 1e3:6.1f} ms")


if __name__ == "__main__":
    main()

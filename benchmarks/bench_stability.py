"""Speed of ``f16verify stability``: a whole command in a fresh process, and the analysis alone.

Run on demand:  python benchmarks/bench_stability.py [--repeat 5] [--loops q1,alpha2]

Reports (median of ``--repeat`` runs, wall clock):
(a) ``import control`` in a fresh interpreter - the floor of any call that builds the loops;
(b) ``f16verify stability --loop X`` in a fresh process, memo off (``F16VERIFY_NO_CACHE=1``):
    interpreter start, imports, analysis, printing;
(c) the same call answered from the memo (as after ``run-all`` or any earlier call);
(d) ``analyse_loop(X)`` in a warm process (pole table + Γ-region, imag axis).
The memo lives in a temporary ``XDG_CACHE_HOME`` so the user's cache is not touched.
"""
from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time


def _wall(cmd: list[str], env: dict[str, str], repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        subprocess.run(cmd, env=env, check=True, stdout=subprocess.DEVNULL)
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--loops", default="q1,V1,theta1,alpha2,gamma1,nz1")
    args = ap.parse_args()
    loops = args.loops.split(",")
    cli = [sys.executable, "-c", "from f16verify.cli import main; main()"]
    with tempfile.TemporaryDirectory() as cache_home:
        env = dict(os.environ, XDG_CACHE_HOME=cache_home)
        # compiled kernels are not involved, but keep numba's cache where the user has it
        env.setdefault("NUMBA_CACHE_DIR", os.path.join(os.path.expanduser("~"), ".cache", "f16verify",
                                                        "bench-numba"))
        no_memo = dict(env, F16VERIFY_NO_CACHE="1")
        imp = _wall([sys.executable, "-c", "import control"], env, args.repeat)
        print(f"(a) import control, fresh interpreter            {imp:6.2f} s")
        from f16verify.analysis import analyse_loop

        for lid in loops:
            cold = _wall([*cli, "stability", "--loop", lid], no_memo, args.repeat)
            subprocess.run([*cli, "stability", "--loop", lid], env=env, check=True, stdout=subprocess.DEVNULL)
            memo = _wall([*cli, "stability", "--loop", lid], env, args.repeat)
            analyse_loop(lid)
            times = []
            for _ in range(args.repeat):
                t = time.perf_counter()
                analyse_loop(lid)
                times.append(time.perf_counter() - t)
            print(f"{lid:7s} (b) fresh process, no memo {cold:6.2f} s   (c) from the memo {memo:6.2f} s   "
                  f"(d) analyse_loop {statistics.median(times):6.3f} s")


if __name__ == "__main__":
    main()

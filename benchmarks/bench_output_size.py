"""Size of a run-all report folder against the issue-13 target (default output <= 15 MB).

Run on demand:  python benchmarks/bench_output_size.py [--folder DIR] [--limit-mb 15]

Without ``--folder`` it runs ``f16verify run-all --no-pdf --jobs 2`` into a temporary folder
(about a minute warm on 2 quiet cores) and reports its wall and CPU time too; with ``--folder``
it measures an existing report folder.  Prints the total and the share of index.html, the
time-series files and everything else, and exits 1 when the total exceeds the limit.
"""
from __future__ import annotations

import argparse
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def folder_sizes(folder: Path) -> dict[str, int]:
    """Bytes of index.html, of the time-series files, of the other files and in total."""
    files = [p for p in folder.rglob("*") if p.is_file()]
    html = sum(p.stat().st_size for p in files if p.name == "index.html" and p.parent == folder)
    series = sum(p.stat().st_size for p in files if p.name.endswith((".csv", ".csv.gz")))
    total = sum(p.stat().st_size for p in files)
    return {"index.html": html, "time series": series, "other": total - html - series, "total": total,
            "files": len(files)}


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--folder", type=Path, default=None)
    ap.add_argument("--limit-mb", type=float, default=15.0)
    args = ap.parse_args()
    folder = args.folder
    if folder is None:
        folder = Path(tempfile.mkdtemp(prefix="f16verify-size-")) / "report"
        t0 = time.perf_counter()
        p = subprocess.run([sys.executable, "-m", "f16verify.cli", "run-all", "--out", str(folder), "--no-pdf",
                            "--jobs", "2"], capture_output=True, text=True, env=None)
        wall = time.perf_counter() - t0
        cpu = resource.getrusage(resource.RUSAGE_CHILDREN)
        print(f"run-all --no-pdf --jobs 2: exit {p.returncode}, wall {wall:.1f} s, "
              f"CPU {cpu.ru_utime + cpu.ru_stime:.1f} s")
    sizes = folder_sizes(folder)
    for key, value in sizes.items():
        print(f"{key:<12} {value / 1e6:8.2f} MB" if key != "files" else f"{key:<12} {value:8d}")
    ok = sizes["total"] <= args.limit_mb * 1e6
    print(f"total {'<=' if ok else '>'} {args.limit_mb:g} MB")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())

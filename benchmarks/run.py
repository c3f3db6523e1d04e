"""Run every benchmark in this folder, one after another: ``python benchmarks/run.py``.

Each ``bench_*.py`` prints its own timings and the ratio against the baseline a
user would otherwise write; this script only runs them (in fresh processes, so
import times are counted as a user would see them) and reports their exit codes.
Add ``-k NAME`` to run only the benchmarks whose file name contains NAME.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("-k", default="", help="only benchmarks whose file name contains this")
    args = p.parse_args()
    failed = 0
    for path in sorted(HERE.glob("bench_*.py")):
        if args.k not in path.name:
            continue
        print(f"=== {path.name}", flush=True)
        t0 = time.perf_counter()
        rc = subprocess.call([sys.executable, str(path)])
        print(f"=== {path.name}: exit {rc}, {time.perf_counter() - t0:.1f} s wall\n", flush=True)
        failed += rc != 0
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())

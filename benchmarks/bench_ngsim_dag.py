"""Pairs per second of a 3-lane NGSIM section through the data analysis, on ``--cores`` cores.

Usage::

    python benchmarks/bench_ngsim_dag.py [--cores 2] [--batch-size 250] [--seed 3] [--keep]

The section is the one of ``tests/test_ngsim_dag.py``: ``wavetime.synthetic_ngsim`` with
its defaults (3 lanes, about 500 pairs of at least 30 s, cut-ins), Newell's tau = 1.2 s and
w = 5 m/s, seed 3, written as a classic NGSIM CSV and run as one data set (``format:
ngsim``) of the smoke config with the production ``newell`` section, targets ``newell, adf,
vasicek, ou_robust`` ``.parquet`` (the work directory and command of
``benchmarks/_scaling_ngsim.py``). The test checks that the pairs and the calibrated w and
tau are right; how fast they come is measured here, because a timing assertion in a test
depends on the machine's load.

Prints the pairs, the wall time, the CPU time of the whole process tree, pairs/s of wall
time, the load average, pairs/s from the CPU time (``pairs / (CPU / cores)``: what the cores
would give if nothing else ran on them), and the figure against issue 10's target (>= 10
pairs/s on 2 cores).
"""

from __future__ import annotations

import argparse
import os
import shutil
import sys
import tempfile
from pathlib import Path

# the script's folder is on sys.path when it is run as ``python benchmarks/...``
from _scaling_ngsim import _cmd, _timed, _workdir

TAU_S, W_MPS = 1.2, 5.0
TARGET_PAIRS_PER_S = 10.0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--cores", type=int, default=2)
    ap.add_argument("--batch-size", type=int, default=250)
    ap.add_argument("--seed", type=int, default=3)
    ap.add_argument("--keep", action="store_true", help="keep the temporary work directory")
    args = ap.parse_args(argv)

    import pandas as pd

    from wavetime.synthetic_ngsim import synthetic_ngsim, write_ngsim

    root = Path(tempfile.mkdtemp(prefix="wavetime_ngsim_dag_"))
    try:
        wd = _workdir(root, args.batch_size)
        data = synthetic_ngsim(tau_s=TAU_S, w_mps=W_MPS, seed=args.seed)
        write_ngsim(data, wd / "data" / "ngsim" / "us101_synthetic.csv")
        print(f"3-lane NGSIM section in {wd}, -c{args.cores}, batch_size {args.batch_size} ...")
        wall, cpu, _ = _timed(_cmd(args.cores), wd)
        pairs = len(pd.read_parquet(wd / "results-smoke" / "ngsim" / "newell.parquet"))
    except RuntimeError as exc:
        print(f"FAILED: {exc}", file=sys.stderr)
        return 1
    finally:
        if not args.keep:
            shutil.rmtree(root, ignore_errors=True)
    rate = pairs / wall
    load = ", ".join(f"{x:.2f}" for x in os.getloadavg())
    print(f"pairs           {pairs}")
    print(f"wall            {wall:.1f} s")
    print(f"CPU (tree)      {cpu:.1f} s  ({cpu / pairs:.3f} s/pair)")
    print(f"pairs/s (wall)  {rate:.1f}")
    print(f"pairs/s (CPU)   {pairs / (cpu / args.cores):.1f}  (pairs / (CPU / {args.cores} cores))")
    print(f"load average    {load}  (nproc {os.cpu_count()})")
    verdict = "met" if rate >= TARGET_PAIRS_PER_S else "NOT MET"
    print(f"target          >= {TARGET_PAIRS_PER_S:g} pairs/s on 2 cores: {verdict}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

"""The robust OU fit of every shipped series at several of its own steps (docs/ALPHA.md:
the robust α also depends on its step). Reads ``results/*/wave_travel_time`` of a
finished ``snakemake -c2`` run and prints the median α per data set and step, and the seconds
per series.

Run: ``python benchmarks/robust_by_step.py [--results results] [--steps 0.5 1 2 5]``.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
import pandas as pd

from wavetime.stats import integrated_ou_mle


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--results", default="results")
    ap.add_argument("--steps", type=float, nargs="+", default=[0.5, 1.0, 2.0, 5.0])
    ap.add_argument("--dt", type=float, default=0.1)
    args = ap.parse_args()
    root = Path(args.results)
    for ds in sorted(p.parent.name for p in root.glob("*/wave_travel_time")):
        series = [
            g["tau_tilde_s"].to_numpy()
            for f in sorted((root / ds / "wave_travel_time").glob("*.parquet"))
            for _, g in pd.read_parquet(f).groupby(["follower", "segment"])
        ]
        cells = []
        for step in args.steps:
            t0 = time.perf_counter()
            fits = [integrated_ou_mle(s, args.dt, step_s=step, min_obs=20) for s in series]
            per = (time.perf_counter() - t0) / max(len(series), 1)
            alpha = [f.alpha for f in fits if f.valid]
            med = float(np.median(alpha)) if alpha else float("nan")
            cells.append(
                f"step {step:g} s: alpha {med:.3g} ({len(alpha)}/{len(series)}, {per * 1e3:.0f} ms)"
            )
        print(f"{ds:10s} " + " | ".join(cells))


if __name__ == "__main__":
    main()

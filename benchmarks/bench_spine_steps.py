"""CPU per pair of each spine step (steps 2-5) on synthetic NGSIM pieces, in one process.

Usage::

    python benchmarks/bench_spine_steps.py [--per-lane 40] [--cutins 4] [--seed 2]

A synthetic NGSIM section (:func:`wavetime.synthetic_ngsim.synthetic_ngsim`, 3 lanes,
Newell's rule) is cut into its leader-follower pieces of >= 30 s
(:func:`wavetime.pipeline.batch.file_runs`, :func:`~wavetime.pipeline.batch.split_file`),
and every piece goes through the functions a spine batch calls
(:func:`wavetime.pipeline.batch.run_batch`'s chain, and the τ̃ model comparison of issue 17
with its defaults) with the production ``newell``, ``adf`` and ``ou_robust`` sections of
``config/config.yaml``. Printed: process CPU time per pair of each step (the first three
pieces are a warm-up: numba's cache load), and their sum — the science part of
``bench_scaling.py --ngsim``'s job CPU per pair (the rest is ingest, start-up and Parquet
I/O). One thread (``OPENBLAS_NUM_THREADS=1`` is set before numpy is imported).
"""

from __future__ import annotations

import argparse
import collections
import os
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import yaml  # noqa: E402 - after the thread setting

REPO = Path(__file__).resolve().parents[1]
LIMITS = {"dt_s": 0.1, "min_duration_s": 30.0}
WARM_UP = 3


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--per-lane", type=int, default=40, help="vehicles per lane")
    ap.add_argument("--cutins", type=int, default=4)
    ap.add_argument("--seed", type=int, default=2)
    args = ap.parse_args()

    import wavetime.pipeline.batch as batch
    from wavetime.pipeline.analysis import calibrate_run, stationarity_run, wave_travel_time_run
    from wavetime.pipeline.robust import adequacy_run, by_interval_run, robust_run
    from wavetime.pipeline.tau_models import tau_models_run, tau_models_steps_run
    from wavetime.synthetic_ngsim import synthetic_ngsim, write_ngsim

    full = yaml.safe_load((REPO / "config" / "config.yaml").read_text())
    n, rob = full["newell"], full["ou_robust"]
    newell_kw = {
        "tau_bounds_s": n["tau_bounds_s"],
        "w_bounds_mps": n["w_bounds_mps"],
        "vmax_mps": n.get("vmax_mps"),
        "n_starts": n["n_starts"],
        "ga": n["ga"],
        "seed": 1,
        "pool_w": False,
        "w_profile_points": n.get("w_profile_points", 41),
    }
    with tempfile.TemporaryDirectory(prefix="bench_spine_steps_") as tmp:
        data = synthetic_ngsim(n_per_lane=args.per_lane, n_cutins=args.cutins, seed=args.seed)
        path = write_ngsim(data, Path(tmp) / "section.csv")
        runs, _ = batch.file_runs(path, "ngsim", LIMITS)
        reader = {"format": "ngsim", "limits": LIMITS, "options": {}, "on_bad_input": "stop"}
        bundle = str(Path(tmp) / "bundle.parquet")
        canon_paths = [str(Path(tmp) / "c" / f"{r}.parquet") for r in runs]
        batch.split_file(path, runs, canon_paths, reader, {bundle: runs})
        canon = batch.read_canonical([bundle])

    cpu: collections.Counter[str] = collections.Counter()

    def timed(step: str, f, *a, **kw):
        t0 = time.process_time()
        out = f(*a, **kw)
        cpu[step] += time.process_time() - t0
        return out

    for i, run in enumerate(runs):
        c = canon[run]
        nw = timed("Newell GA + w profile", calibrate_run, c, dataset="s", **newell_kw)
        seg = {"segments": "none", "segment_params": {}}
        wtt = timed("tau~ (eq. 4-5)", wave_travel_time_run, c, nw, dt_s=0.1, **seg)
        timed("ADF + Vasicek", stationarity_run, wtt, run=run, dt_s=0.1, adf=full["adf"])
        timed(
            "robust OU fit (3 w)",
            robust_run,
            wtt,
            c,
            nw,
            run=run,
            dt_s=0.1,
            step_s=rob["step_s"],
            min_obs=rob["min_obs"],
            smoothing_s=rob.get("smoothing_s", "auto"),
        )
        iv = rob["intervals_s"]
        timed("dt diagnostic", by_interval_run, wtt, run=run, dt_s=0.1, intervals_s=iv)
        timed(
            "adequacy (LB, ADF/PP/KPSS)",
            adequacy_run,
            wtt,
            run=run,
            dt_s=0.1,
            lags=rob["ljung_box_lags"],
            regression=full["adf"]["regression"],
        )
        tm = timed("tau_models comparison", tau_models_run, wtt, c, run=run, dt_s=0.1)
        timed("tau_models steps 0.5/1/2 s", tau_models_steps_run, wtt, tm, run=run, dt_s=0.1)
        if i == WARM_UP - 1:
            cpu.clear()
    pairs = len(runs) - WARM_UP
    print(
        f"{pairs} NGSIM pieces of >= 30 s (after {WARM_UP} warm-up), 1 thread, "
        f"nproc {os.cpu_count()}"
    )
    for step, s in cpu.items():
        print(f"  {step:28s} {1000 * s / pairs:7.2f} ms CPU per pair")
    print(f"  {'total (steps 2-5)':28s} {1000 * sum(cpu.values()) / pairs:7.2f} ms CPU per pair")
    return 0


if __name__ == "__main__":
    sys.exit(main())

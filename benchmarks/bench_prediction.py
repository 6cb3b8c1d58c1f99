"""Cost of issue 19's prediction step (wavetime.prediction) on the default run's data sets.

For every platoon data set of the default run (``--datasets``, default vicolungo and zalazone)
it reads the pipeline's outputs from ``--results`` (canonical runs, ``newell.parquet``,
``ou_robust.parquet`` and ``tau_models.parquet`` when present - run the default target first),
then times :func:`wavetime.prediction.predict_dataset` with ``R = --runs`` (200) for every
model, leave-one-run-out, on ``--threads`` numba threads, after one warm-up call on the first
run (numba compile / cache load and imports are reported apart). It also prints the throughput
of :func:`wavetime.model.simulate_chain` in each kernel mode (walk, ouf, Laval) in
vehicle-steps per second (followers x 0.1 s samples x runs) on the bench_model.py case
(25 vehicles x 6000 steps x 200 runs). Run: ``python benchmarks/bench_prediction.py``.
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

import numpy as np
import pandas as pd

from wavetime import model as m
from wavetime.prediction import Platoon, PredictionSettings, predict_dataset


def _load(results: Path, ds: str) -> tuple[list[Platoon], pd.DataFrame, pd.DataFrame, object]:
    runs = sorted((results / ds / "canonical").glob("*.parquet"))
    platoons = [Platoon.from_canonical(pd.read_parquet(f), 0.1, str(f)) for f in runs]
    tau = results / ds / "tau_models.parquet"
    return (
        platoons,
        pd.read_parquet(results / ds / "newell.parquet"),
        pd.read_parquet(results / ds / "ou_robust.parquet"),
        pd.read_parquet(tau) if tau.exists() else None,
    )


def _kernel_rates(threads: int) -> None:
    p = m.StochasticNewellParams.from_paper_table3()
    n_f, steps, runs = 24, 6000, 200
    x = 11.1111 * np.arange(steps + 1) * 0.1
    x0, v0 = x[0] - 20.0 * np.arange(1, n_f + 1), np.full(n_f, 11.1111)
    cases = {
        "walk": {},
        "ouf": {"process": m.TauProcess("ouf", alpha=0.5, kappa=0.08, sigma=0.03)},
        "laval": {"laval": m.LavalParams(22.2)},
    }
    for name, kw in cases.items():
        k = m.tau_steps(steps * 0.1, p.tau_s)
        shape = m.chain_normals_shape(runs, n_f, k, kw.get("process"))
        z = m.standard_normals(1, shape)

        def run(kw=kw, z=z):
            return m.simulate_chain(
                x, x0, v0, p, n_runs=runs, seed=1, normals=z, threads=threads, **kw
            )

        run()
        best = min(_timed(run) for _ in range(3))
        rate = n_f * steps * runs / best
        print(f"  simulate_chain {name:5s}: {rate:.3g} vehicle-steps/s ({best:.2f} s)")


def _timed(fn) -> float:
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--results", default="results")
    ap.add_argument("--datasets", nargs="+", default=["vicolungo", "zalazone"])
    ap.add_argument("--runs", type=int, default=200)
    ap.add_argument("--threads", type=int, default=2)
    args = ap.parse_args()
    print(f"nproc {os.cpu_count()}, numba threads {args.threads}, R = {args.runs}")
    settings = PredictionSettings(n_runs=args.runs, seed=20190618)
    data = {ds: _load(Path(args.results), ds) for ds in args.datasets}
    first = next(iter(data.values()))
    t0 = time.perf_counter()
    predict_dataset(first[0][:2], *first[1:], PredictionSettings(n_runs=2, n_boot=2, seed=1))
    print(f"warm-up (compile / cache load): {time.perf_counter() - t0:.1f} s")
    total = total_cpu = 0.0
    for ds, (platoons, newell, robust, tau) in data.items():
        t0, c0 = time.perf_counter(), time.process_time()
        pred = predict_dataset(platoons, newell, robust, tau, settings, threads=args.threads)
        dt, cpu = time.perf_counter() - t0, time.process_time() - c0
        total += dt
        total_cpu += cpu
        samples = sum(p.time_s.size * (p.n_vehicles - 1) for p in platoons)
        print(
            f"{ds}: {len(platoons)} runs, {samples} follower-samples, {len(settings.models)} "
            f"models x R = {args.runs}: {dt:.1f} s wall, {cpu:.1f} s CPU "
            f"({len(pred.scores)} follower scores)"
        )
    print(
        f"all data sets: {total:.1f} s wall, {total_cpu:.1f} s CPU (target <= 60 s on 2 cores); "
        f"load average {os.getloadavg()[0]:.1f}"
    )
    _kernel_rates(args.threads)


if __name__ == "__main__":
    main()

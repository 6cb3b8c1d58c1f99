"""Throughput of the stochastic Newell kernels (wavetime.model).

Prints vehicle-steps per second (simulated followers x 0.1 s output samples x runs) for the
brief's case: a 25-vehicle platoon (leader + 24 followers) x 6000 steps (600 s at 0.1 s) x 200
runs, with 1 and 2 numba threads; the seeded call (which draws its normals with
``standard_normals``, numpy ``Generator`` streams, before the kernel) vs caller-given normals
(``common_normals``, drawn beforehand, so the kernel alone); the cost per normal of
``standard_normals``; and the fused platoon-statistics and ARMPSE kernels of the GA
calibrations (eq. 27, eq. 28-29). Each case is run once to compile/warm up (and to fault in
the memory), then timed as the best of ``--repeat`` runs. Run: ``python benchmarks/bench_model.py``.
"""

from __future__ import annotations

import argparse
import os
import time

import numba
import numpy as np

from wavetime import model as m


def best_of(fn, repeat: int) -> float:
    fn()
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=200)
    ap.add_argument("--followers", type=int, default=24)
    ap.add_argument("--steps", type=int, default=6000)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()

    p = m.StochasticNewellParams.from_paper_table3()
    dt = 0.1
    dur = args.steps * dt
    vs = args.followers * args.steps * args.runs
    print(
        f"nproc={os.cpu_count()} numba={numba.__version__} "
        f"max_threads={numba.config.NUMBA_NUM_THREADS} load={os.getloadavg()[0]:.2f}"
    )
    print(
        f"platoon: {args.followers + 1} vehicles x {args.steps} steps x {args.runs} runs "
        f"= {vs:.3g} follower-steps (Table 3, leader 40 km/h, tau = {p.tau_s} s -> "
        f"{m.tau_steps(dur, p.tau_s, dt)} model steps per follower)"
    )
    k = m.tau_steps(dur, p.tau_s, dt)
    for threads in (1, 2):
        if threads > numba.config.NUMBA_NUM_THREADS:
            continue
        t_rng = best_of(
            lambda threads=threads: m.simulate_platoon(
                40 / 3.6,
                args.followers,
                p,
                n_runs=args.runs,
                seed=1,
                duration_s=dur,
                threads=threads,
            ),
            args.repeat,
        )
        z = m.standard_normals(1, (args.runs, args.followers, k))
        t_cn = best_of(
            lambda threads=threads, z=z: m.simulate_platoon(
                40 / 3.6,
                args.followers,
                p,
                n_runs=args.runs,
                seed=1,
                duration_s=dur,
                threads=threads,
                common_normals=z,
            ),
            args.repeat,
        )
        print(
            f"  threads={threads}: seeded (normals drawn by numpy) {vs / t_rng:.3g} veh-steps/s "
            f"({t_rng:.3f} s); pre-drawn normals {vs / t_cn:.3g} veh-steps/s ({t_cn:.3f} s)"
        )
    g = np.random.default_rng(0)
    n = 10_000_000
    t_np = best_of(lambda: g.standard_normal(n), 1)
    t_sn = best_of(lambda: m.standard_normals(0, (args.runs, n // args.runs)), 1)
    print(
        f"normals: numpy Generator {t_np / n * 1e9:.1f} ns each; standard_normals with "
        f"{args.runs} spawned streams {t_sn / n * 1e9:.1f} ns each (1 thread)"
    )

    # fused platoon statistics (eq. 27): P = 50 candidates x R = 20 runs x 24 followers x 6000
    pa = np.tile(p.as_array(), (50, 1))
    pa[:, 2] = np.linspace(0.8, 1.4, 50)
    z = m.standard_normals(3, (20, args.followers, m.tau_steps(dur, 0.8, dt)))
    for threads in (1, 2):
        if threads > numba.config.NUMBA_NUM_THREADS:
            continue
        t_s = best_of(
            lambda threads=threads: m.platoon_statistics_population(
                40 / 3.6, pa, z, duration_s=dur, threads=threads
            ),
            args.repeat,
        )
        n_vs = 50 * 20 * args.followers * args.steps
        print(
            f"  platoon stats P=50 x R=20 x {args.followers} x {args.steps}, threads={threads}: "
            f"{t_s * 1e3:.1f} ms ({n_vs / t_s:.3g} veh-steps/s)"
        )

    # fused ARMPSE (eq. 28-29): 1 follower, 3000 samples (300 s), R = 200, P = 50 candidates
    t = np.arange(3001) * dt
    x_lead = 100 + np.cumsum(np.clip(10 + 5 * np.sin(t / 10), 0, None)) * dt
    x_f = x_lead - 20.0
    pa = np.tile(p.as_array(), (50, 1))
    pa[:, 2] = np.linspace(0.8, 1.4, 50)
    z = m.standard_normals(2, (200, m.tau_steps(300.0, 0.8, dt)))
    for threads in (1, 2):
        if threads > numba.config.NUMBA_NUM_THREADS:
            continue
        t_a = best_of(
            lambda threads=threads: m.trajectory_armpse_population(
                x_lead, x_f, pa, z, dt, threads=threads
            ),
            args.repeat,
        )
        n_vs = 50 * 200 * 3000
        print(
            f"  ARMPSE P=50 x R=200 x T=3000, threads={threads}: {t_a * 1e3:.1f} ms "
            f"({n_vs / t_a:.3g} candidate-run-samples/s)"
        )


if __name__ == "__main__":
    main()

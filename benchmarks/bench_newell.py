"""Benchmark the Newell calibration (eq. 1-3, 6) against scipy's differential evolution.

Usage::

    python benchmarks/bench_newell.py [--pairs N] [--repeat R] [--max-samples M]

On the 10 real Hefei leader-follower pairs (``data/raw/hefei``, 2298-2917 samples each at
0.1 s; longer ones would be truncated to ``--max-samples``), it times

* ``wavetime.newell.calibrate_newell`` with ``n_starts=1`` and with the default ``n_starts``
  (GA with the default ``GAConfig``, population scored by one numba call per generation, then
  the Nelder-Mead polish), and
* ``scipy.optimize.differential_evolution`` at its defaults (``polish=True``) on the *same*
  objective in scalar form: the same numba kernel scoring one candidate per call, on the same
  samples and bounds, and - for reference - on a scalar objective composed from the public
  functions (``rmspe(d, x_l - newell_trajectory(...))``, which re-validates its input at
  every call).

It prints the eq. 6 value (RMPSE as printed) of each method per pair, whether the GA is at
least as good as DE, the throughput in pairs per second per core (one thread; CPU time of
this process, so other jobs on the machine disturb it less than wall time) and the speed
ratio. ``--pairs N`` calibrates N pairs, cycling through the 10 files with fresh seeds.
Each timing is the minimum over ``--repeat`` repetitions.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402 - thread variables are set before numpy/numba load
import functools  # noqa: E402 - thread variables are set before numpy/numba load
import time  # noqa: E402 - thread variables are set before numpy/numba load
from pathlib import Path  # noqa: E402 - thread variables are set before numpy/numba load

import numpy as np  # noqa: E402 - thread variables are set before numpy/numba load
from scipy.optimize import differential_evolution  # noqa: E402 - thread variables are set before numpy/numba load

from wavetime.ga import GAConfig  # noqa: E402 - thread variables are set before numpy/numba load
from wavetime.meta import derive_seed  # noqa: E402 - thread variables are set before numpy/numba load
from wavetime.newell import (  # noqa: E402 - thread variables are set before numpy/numba load
    RmspeObjective,
    calibrate_newell,
    default_vmax_mps,
    newell_trajectory,
    rmspe,
)

HEFEI = Path(__file__).resolve().parents[1] / "data" / "raw" / "hefei"
TAU_BOUNDS = (0.1, 3.0)
W_BOUNDS = (1.0, 10.0)


def load_pairs(max_samples: int) -> list[tuple[str, np.ndarray, np.ndarray, np.ndarray]]:
    """The Hefei pairs as ``(name, time_s, x_leader_m, x_follower_m)``, at most ``max_samples``."""
    pairs = []
    for path in sorted(HEFEI.glob("dataVehicle*.txt")):
        a = np.loadtxt(path)[:max_samples]
        pairs.append((path.stem, (a[:, 0] - a[0, 0]) * 0.1, a[:, 1], a[:, 2]))
    return pairs


def timed(fn, repeat: int):
    """Run ``fn`` ``repeat`` times; return its last result and the min CPU and wall times."""
    cpu, wall, out = np.inf, np.inf, None
    for _ in range(repeat):
        c0, w0 = time.process_time(), time.perf_counter()
        out = fn()
        cpu = min(cpu, time.process_time() - c0)
        wall = min(wall, time.perf_counter() - w0)
    return out, cpu, wall


def de_lean(t, xl, xf, vmax, seed):
    """DE on the numba kernel, one candidate per call (the scalar version of the objective)."""
    prep = RmspeObjective(t, xl, xf, vmax, TAU_BOUNDS[1])
    tb, wb = np.empty(1), np.empty(1)

    def fun(x):
        tb[0], wb[0] = x[0], x[1]
        return float(prep.score(tb, wb)[0])

    return differential_evolution(fun, [TAU_BOUNDS, W_BOUNDS], seed=seed)


def de_public(t, xl, xf, vmax, seed):
    """DE on a scalar objective composed from the public functions (validates every call)."""
    i0 = int(round(TAU_BOUNDS[1] / (t[1] - t[0])))
    d_obs = (xl - xf)[i0:]

    def fun(x):
        xn = newell_trajectory(t, xl, xf, x[0], x[1], vmax)
        return rmspe(d_obs, (xl - xn)[i0:])

    return differential_evolution(fun, [TAU_BOUNDS, W_BOUNDS], seed=seed)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--pairs", type=int, default=10, help="number of pair calibrations")
    ap.add_argument("--repeat", type=int, default=3, help="repetitions per timing (min kept)")
    ap.add_argument("--max-samples", type=int, default=3000, help="truncate longer pairs")
    ap.add_argument("--no-public", action="store_true", help="skip the public-API DE baseline")
    args = ap.parse_args()

    pairs = load_pairs(args.max_samples)
    ga = GAConfig()
    print(
        f"nproc={os.cpu_count()}  affinity={len(os.sched_getaffinity(0))} cores  "
        f"threads=1  GAConfig={ga}"
    )
    # warm-up: load/compile the numba kernels outside the timings
    calibrate_newell(*pairs[0][1:], ga=ga, seed=0, n_starts=1)

    rows = []
    for j in range(args.pairs):
        name, t, xl, xf = pairs[j % len(pairs)]
        seed = derive_seed(2024, name, j)
        vmax = default_vmax_mps(t, xf)
        kw = dict(tau_bounds_s=TAU_BOUNDS, w_bounds_mps=W_BOUNDS, vmax_mps=vmax, ga=ga, seed=seed)
        g1, c1, w1 = timed(
            functools.partial(calibrate_newell, t, xl, xf, n_starts=1, **kw), args.repeat
        )
        g3, c3, w3 = timed(functools.partial(calibrate_newell, t, xl, xf, **kw), args.repeat)
        de, cd, wd = timed(functools.partial(de_lean, t, xl, xf, vmax, seed % 2**32), args.repeat)
        if args.no_public:
            dp, cp = None, np.nan
        else:
            dp, cp, _ = timed(functools.partial(de_public, t, xl, xf, vmax, seed % 2**32), 1)
        rows.append(
            dict(
                name=name,
                m=t.size,
                ga1=g1,
                ga3=g3,
                de=de,
                dp=dp,
                c1=c1,
                c3=c3,
                cd=cd,
                cp=cp,
                w1=w1,
                wd=wd,
            )
        )
        print(
            f"{name:16s} M={t.size:5d}  GA(1 start) rmspe={g1['rmspe']:.12f} "
            f"tau={g1['tau_s']:.4f} w={g1['w_mps']:.4f} evals={g1['n_evals']:4d} "
            f"{c1 * 1e3:6.2f} ms | GA({g3['n_starts']}) rmspe={g3['rmspe']:.12f} "
            f"{c3 * 1e3:6.2f} ms | DE rmspe={de.fun:.12f} tau={de.x[0]:.4f} w={de.x[1]:.4f} "
            f"nfev={de.nfev:4d} {cd * 1e3:6.2f} ms"
            + ("" if dp is None else f" | DE(public API) {cp * 1e3:6.1f} ms"),
            flush=True,
        )

    n = len(rows)
    ga_rm = np.array([r["ga1"].rmspe for r in rows])
    ga3_rm = np.array([r["ga3"].rmspe for r in rows])
    de_rm = np.array([r["de"].fun for r in rows])
    rel = (ga_rm - de_rm) / de_rm
    c1, c3, cd = (np.sum([r[k] for r in rows]) for k in ("c1", "c3", "cd"))
    w1, wd = (np.sum([r[k] for r in rows]) for k in ("w1", "wd"))
    print()
    print(f"pairs={n}  mean M={np.mean([r['m'] for r in rows]):.0f} samples")
    print(
        f"eq. 6 (as printed), mean over pairs: GA(1 start)={ga_rm.mean():.12f}  "
        f"GA({rows[0]['ga3']['n_starts']} starts)={ga3_rm.mean():.12f}  DE={de_rm.mean():.12f}"
    )
    print(
        f"GA(1 start) <= DE on {(ga_rm <= de_rm * (1 + 1e-12)).sum()}/{n} pairs; "
        f"(GA - DE)/DE: min={rel.min():.2e} median={np.median(rel):.2e} max={rel.max():.2e}"
    )
    print(
        f"throughput (CPU time, 1 core): GA n_starts=1 {n / c1:7.1f} pairs/s/core | "
        f"GA n_starts={rows[0]['ga3']['n_starts']} {n / c3:7.1f} | DE {n / cd:7.1f}"
    )
    print(
        f"throughput (wall time):        GA n_starts=1 {n / w1:7.1f} pairs/s      | "
        f"DE {n / wd:7.1f}"
    )
    print(
        f"speed ratio DE / GA(n_starts=1): {cd / c1:.2f}x (CPU), {wd / w1:.2f}x (wall); "
        f"evaluations GA={np.mean([r['ga1']['n_evals'] for r in rows]):.0f} "
        f"DE={np.mean([r['de'].nfev for r in rows]):.0f} per pair"
    )
    if not args.no_public:
        cp = np.sum([r["cp"] for r in rows])
        dp_rm = np.array([r["dp"].fun for r in rows])
        print(
            f"reference: DE on the public-API scalar objective: {n / cp:7.1f} pairs/s/core, "
            f"ratio to GA(n_starts=1) {cp / c1:.2f}x, mean eq. 6 {dp_rm.mean():.12f}"
        )


if __name__ == "__main__":
    main()

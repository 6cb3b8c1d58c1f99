"""ms per pair of the w identification (wavetime.wave_speed.w_identification: the eq. 6 profile
in w, the effective sample size and the interval) on the 10 shipped Hefei pairs, after their GA.

Run: ``python benchmarks/bench_wave_speed.py [--repeat R]``. Prints the time per pair (minimum over
``R`` repetitions, CPU time of this process, one thread) and each pair's interval.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "NUMBA_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402 - thread variables are set before numpy/numba load
import time  # noqa: E402 - thread variables are set before numpy/numba load
from pathlib import Path  # noqa: E402 - thread variables are set before numpy/numba load

from wavetime import io as wio  # noqa: E402 - thread variables are set before numpy/numba load
from wavetime.newell import calibrate_newell  # noqa: E402 - as above
from wavetime.wave_speed import w_identification  # noqa: E402 - as above

ROOT = Path(__file__).resolve().parents[1]
TAU_B, W_B = (0.1, 3.0), (3.0, 8.0)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    pairs = []
    for f in sorted((ROOT / "data/raw/hefei").glob("dataVehicle*.txt")):
        canon = wio.read_pairs(f)
        lead, fol = canon[canon.vehicle == 1], canon[canon.vehicle == 2]
        t, xl, xf = (lead.time_s.to_numpy(), lead.position_m.to_numpy(), fol.position_m.to_numpy())
        fit = calibrate_newell(t, xl, xf, tau_bounds_s=TAU_B, w_bounds_mps=W_B, seed=1)
        pairs.append((f.stem, t, xl, xf, fit))
    w_identification(*pairs[0][1:], tau_bounds_s=TAU_B, w_bounds_mps=W_B)  # numba warm-up
    best = float("inf")
    for _ in range(args.repeat):
        c0 = time.process_time()
        results = [
            w_identification(t, xl, xf, fit, tau_bounds_s=TAU_B, w_bounds_mps=W_B)
            for _, t, xl, xf, fit in pairs
        ]
        best = min(best, (time.process_time() - c0) / len(pairs))
    for (name, *_, fit), r in zip(pairs, results, strict=True):
        print(
            f"{name:16s} w={fit.w_mps:.3f} [{r.w_low_mps:.2f}, {r.w_high_mps:.2f}] m/s "
            f"at_bound={r.w_at_bound} M_eff={r.m_eff:.1f}"
        )
    print(f"w_identification: {best * 1e3:.1f} ms per pair (CPU, 1 thread, {os.cpu_count()} cores)")


if __name__ == "__main__":
    main()

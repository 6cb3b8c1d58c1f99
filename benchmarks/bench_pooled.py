"""CPU of the pooled τ̃ comparison with its κ = 0 bootstrap test
(:func:`wavetime.tau_models.pooled_boot.pooled_compare`) on an NGSIM-sized group: N series of
45 samples at 1 s (a 30-60 s leader-follower piece), 0.3 ms white error, B = 99 replicates and
the default budget (5·10⁶ replicates × samples). Two truths: an OUF with one κ (0.08 s⁻¹,
α 0.5 s⁻¹, σ 0.03), where the test rejects κ = 0 and so runs all B replicates, and the
paper's model (α 0.5 s⁻¹, σ 0.012, ξ's mean drawn per series), where it stops early. Over the
budget the test runs on a seeded subsample of the series (docs/TAU_MODELS.md), and the figure
printed is what that costs beside the three pooled fits of the whole group.

Run: ``python benchmarks/bench_pooled.py [--series N] [--truth ouf iou]``.
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse
import time

import numpy as np

from wavetime.tau_models import prepare_series, simulate_member
from wavetime.tau_models.pooled import pooled_fit
from wavetime.tau_models.pooled_boot import MAX_WORK, REPS, null_group, pooled_compare


def _group(truth: str, n_series: int, n_obs: int = 45) -> list:
    rng = np.random.default_rng(5)
    if truth == "iou":  # the paper's model, as the size measurements draw it
        return null_group(rng, n_series, n_obs)
    out = []
    for _ in range(n_series):
        y, _ = simulate_member("ouf", (0.04, 0.58), 0.03, 1.0, n_obs, rng)
        out.append(prepare_series(y[0] + 3e-4 * rng.standard_normal(n_obs), 1.0, 1.0)[0])
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--series", type=int, default=10_000)
    ap.add_argument("--truth", nargs="+", default=["ouf", "iou"], choices=["ouf", "iou"])
    args = ap.parse_args()
    print(f"B = {REPS}, budget {MAX_WORK:.3g} replicates x samples, {os.cpu_count()} cores")
    for truth in args.truth:
        group = _group(truth, args.series)
        t0 = time.process_time()
        for m in ("iou", "ou", "ouf"):
            pooled_fit(group, m)
        fits = time.process_time() - t0
        t0 = time.process_time()
        rows = pooled_compare(group, reps=REPS, seed=1)
        cpu = time.process_time() - t0
        sel = next(f for f in rows if f.selected)
        r = rows[0]
        print(
            f"{truth}: {args.series} series x 45 samples: pooled_compare {cpu:.1f} s CPU "
            f"(the three pooled fits alone {fits:.1f} s); selected {sel.model}, "
            f"LR {r.lr:.3g}, p {r.lr_p:.3g}, {r.lr_boot} replicates; rule: {r.rule}"
        )


if __name__ == "__main__":
    main()

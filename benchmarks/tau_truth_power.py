"""How many series the DAG truth test of tau~'s OUF rates needs (tests/test_tau_models_dag.py).

Usage::

    python benchmarks/tau_truth_power.py [--variant 2] [--runs 40]

Simulates the test's OUF platoons (wavetime.synthetic.synthetic_platoon: 5 followers, 400 s,
alpha 0.5, kappa 0.08, sigma 0.03 1/s; seeds ``[20261221, r, variant]`` as the test draws
them), fits ``ouf`` (1 s step, no smoothing, no measurement error beyond the model's) to the
EXACT tau~ of every follower, and prints the spread of kappa-hat and, by resampling, the
sampling sd of the median of 20 and of 40 series and the probability that such a median lands
within the test's 25 % of the truth: what an unbiased estimator with no measurement at all
would score. Printed 2026-12-21 (variant 2, 40 runs = 200 series): kappa median 0.084, sd
0.046 (CV 58 %); median of 20: sd 12 %, P = 0.92; of 40: sd 7.4 %, P = 0.986.
"""

import argparse

import numpy as np

from wavetime.synthetic import synthetic_platoon
from wavetime.tau_models import fit_member, prepare_series

OUF = {"alpha": 0.5, "kappa": 0.08, "sigma": 0.03}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--variant", type=int, default=2, help="the test's variant index k")
    ap.add_argument("--runs", type=int, default=40, help="platoons of 5 followers")
    args = ap.parse_args()
    rows = []
    for r in range(args.runs):
        sim = synthetic_platoon(
            n_followers=5,
            duration_s=400.0,
            tau0_s=2.0,
            w_mps=5.0,
            speed_noise_mps=0.05,
            seed=np.random.SeedSequence([20261221, r, args.variant]),
            run=f"x_{r}",
            **OUF,
        )
        for _, g in sim.truth.groupby("vehicle"):
            s, _ = prepare_series(g.sort_values("time_s")["tau_tilde_s"].to_numpy(), 0.1, 1.0)
            fit = fit_member(s, "ouf", intervals=False)
            rows.append((fit.kappa, fit.alpha, fit.sigma))
    a = np.array(rows, float)
    k = a[:, 0]
    print(
        f"{len(a)} series: kappa median {np.median(k):.4f} mean {k.mean():.4f} sd {k.std():.4f}"
        f" (truth {OUF['kappa']}); alpha median {np.median(a[:, 1]):.4f};"
        f" sigma median {np.median(a[:, 2]):.4f}"
    )
    rng = np.random.default_rng(0)
    for n in (20, 40):
        if 2 * n > len(k):  # resampling needs a pool well above n
            continue
        meds = np.array([np.median(rng.choice(k, n, replace=False)) for _ in range(4000)])
        p = np.mean(np.abs(meds / OUF["kappa"] - 1) <= 0.25)
        sd = meds.std() / OUF["kappa"]
        print(f"median of {n}: sd {sd:.1%} of the truth, P(within 25 %) {p:.3f}")


if __name__ == "__main__":
    main()

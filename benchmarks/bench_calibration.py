"""Benchmark the stochastic Newell calibrations (eq. 27 platoon; eq. 28-29 trajectories).

Usage::

    python benchmarks/bench_calibration.py [--runs R] [--platoon-runs RP] [--hefei N]
                                           [--reference] [--threads T]

* **Trajectories (section 6.3).** ``calibrate_trajectory`` at ``R = --runs`` (default 200)
  with the default GA (``DEFAULT_TRAJECTORY_GA``) and ``DEFAULT_BOUNDS`` on the real Hefei
  pairs (``data/raw/hefei/dataVehicle*.txt``) and on the Vicolungo pairs of the human runs
  (``data/raw/openacc/Vicolungo/JRC-VC_280219_part{2,3}.csv.gz`` read by
  ``wavetime.io.read_openacc``; a run the reader rejects is reported and skipped). Prints the
  wall/CPU seconds, the ARMPSE (eq. 29, as printed) and the calibrated parameters per pair,
  the ARMPSE statistics (Fig. 12b) and the implied total for 10 Hefei + 8 Vicolungo pairs.
  ``--reference`` also runs a 3x larger GA per Hefei pair to show what the default budget
  leaves on the table.
* **Platoon (section 6.1).** ``calibrate_platoon`` on each human Vicolungo run alone and on
  both jointly (one parameter set, mean eq. 27) at ``R = --platoon-runs`` (default 50),
  printed next to the paper's Table 3; and eq. 27 of Table 3 itself on the same runs.

Times are wall-clock on the machine as it is (other jobs disturb them); ``--threads`` sets
numba's thread count (default: numba's, i.e. all cores).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from wavetime import calibration as C
from wavetime.ga import GAConfig
from wavetime.model import KMH, StochasticNewellParams
from wavetime.results import row

ROOT = Path(__file__).resolve().parents[1]
HEFEI = ROOT / "data" / "raw" / "hefei"
VICOLUNGO = [
    ROOT / "data" / "raw" / "openacc" / "Vicolungo" / f"JRC-VC_280219_part{k}.csv.gz"
    for k in (2, 3)
]
PLATOON_WINDOW_S = 20.0  # skip the model platoon's start transient (equilibrium start)


def hefei_targets(n: int) -> list[tuple[str, dict]]:
    """``(name, trajectory targets)`` of the first ``n`` Hefei pairs."""
    out = []
    for path in sorted(HEFEI.glob("dataVehicle*.txt"))[:n]:
        a = np.loadtxt(path)  # frame (0.1 s), x_l, x_f, v_l, v_f, leader length
        t = (a[:, 0] - a[0, 0]) * 0.1
        out.append((path.stem, C.trajectory_targets(t, a[:, 1], a[:, 3], a[:, 2], a[:, 4])))
    return out


def vicolungo_runs() -> list[tuple[str, object]]:
    """Canonical tables of the human Vicolungo runs that the reader accepts."""
    from wavetime.errors import WavetimeInputError
    from wavetime.io import read_openacc

    runs = []
    for path in VICOLUNGO:
        try:
            runs.append((path.name, read_openacc(path)))
        except WavetimeInputError as exc:
            print(f"  skipped {path.name}: {str(exc)[:160]}...")
    return runs


def fmt_params(r: dict) -> str:
    return (
        f"vmax {r['vmax_mps'] / KMH:6.1f} km/h  a {r['a_mps2']:.2f}  tau {r['tau_s']:.2f}  "
        f"sig~ {r['sigma_tilde_s']:.3f}  s0 {r['s0_m']:.2f}  tt_max {r['tau_tilde_max_s']:.2f}"
    )


def bench_trajectories(args: argparse.Namespace) -> None:
    print(f"== trajectory calibration (eq. 28-29), R = {args.runs}, GA {C.DEFAULT_TRAJECTORY_GA}")
    pairs = [("hefei/" + n, tg) for n, tg in hefei_targets(args.hefei)]
    vic = vicolungo_runs()
    for name, canon in vic:
        for f in range(2, int(canon["vehicle"].max()) + 1):
            pairs.append(
                (
                    f"vicolungo/{name.split('_')[-1].split('.')[0]}/veh{f}",
                    C.pair_trajectory_targets(canon, f),
                )
            )
    # compile outside the timings
    C.calibrate_trajectory(
        pairs[0][1], n_runs=2, ga=GAConfig(pop_size=4, generations=1, polish_evals=0), seed=0
    )
    wall = {"hefei": [], "vicolungo": []}
    armpse = []
    for k, (name, tg) in enumerate(pairs):
        c0, w0 = time.process_time(), time.perf_counter()
        r = C.calibrate_trajectory(tg, n_runs=args.runs, seed=1000 + k, threads=args.threads)
        w, c = time.perf_counter() - w0, time.process_time() - c0
        wall[name.split("/")[0]].append(w)
        armpse.append(r.armpse)
        line = (
            f"  {name:28s} T={tg['n_samples']:5d}  {w:5.2f} s wall {c:5.2f} s cpu  "
            f"evals {r.n_evals:4d}  ARMPSE {r.armpse:.5f}  {fmt_params(row(r))}"
        )
        if args.reference and name.startswith("hefei"):
            big = GAConfig(pop_size=48, generations=40, polish_evals=600)
            ref = C.calibrate_trajectory(
                tg, n_runs=args.runs, ga=big, seed=1000 + k, threads=args.threads
            )
            line += f"  | 3x GA: ARMPSE {ref.armpse:.5f} ({ref.n_evals} evals)"
        print(line, flush=True)
    print("  ARMPSE statistics (Fig. 12b):")
    print(C.armpse_statistics(armpse).to_string(index=False, float_format=lambda v: f"{v:.5f}"))
    h = float(np.mean(wall["hefei"])) if wall["hefei"] else float("nan")
    v = float(np.mean(wall["vicolungo"])) if wall["vicolungo"] else h
    print(
        f"  mean wall per pair: Hefei {h:.2f} s, Vicolungo {v:.2f} s; "
        f"implied total for 10 Hefei + 8 Vicolungo pairs: {10 * h + 8 * v:.1f} s"
    )


def bench_platoon(args: argparse.Namespace) -> None:
    print(f"== platoon calibration (eq. 27), R = {args.platoon_runs}, GA {C.DEFAULT_PLATOON_GA}")
    runs = [
        (n, C.platoon_targets(c, window=(PLATOON_WINDOW_S, float(c["time_s"].max()))))
        for n, c in vicolungo_runs()
    ]
    if not runs:
        print("  no Vicolungo run readable; skipped")
        return
    paper = StochasticNewellParams.from_paper_table3()
    print(f"  paper Table 3:           {fmt_params(C._params_dict(paper))}")
    ev = C.evaluate_platoon(
        [t for _, t in runs], paper, n_runs=args.platoon_runs, seed=7, threads=args.threads
    )
    print(f"  eq. 27 of Table 3 on the runs: {ev['rmpse_per_run']}")
    sets = [([n], [t]) for n, t in runs]
    if len(runs) > 1:
        sets.append(([n for n, _ in runs], [t for _, t in runs]))
    for names, targets in sets:
        w0 = time.perf_counter()
        r = C.calibrate_platoon(targets, n_runs=args.platoon_runs, seed=7, threads=args.threads)
        w = time.perf_counter() - w0
        label = "+".join(n.split("_")[-1].split(".")[0] for n in names)
        print(
            f"  {label:24s} {w:6.2f} s  evals {r.n_evals}  eq.27 {r.objective:.4f}  "
            f"{fmt_params(row(r))}",
            flush=True,
        )
        emp_length = {t["run"]: t["platoon_length_mean_m"] for t in targets}
        for run, g in r.std_profile.groupby("run", sort=True):
            ls = r.length_series
            sim_length = ls.loc[(ls["run"] == run) & ls["in_window"], "platoon_length_sim_mean_m"]
            print(
                f"    {run}: speed std emp {np.round(g['speed_std_emp_mps'].to_numpy(), 2)} "
                f"sim {np.round(g['speed_std_sim_mps'].to_numpy(), 2)} m/s; mean platoon "
                f"length emp {emp_length[run]:.1f} m, sim {sim_length.mean():.1f} m"
            )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--runs", type=int, default=200)
    ap.add_argument("--platoon-runs", type=int, default=50)
    ap.add_argument("--hefei", type=int, default=10)
    ap.add_argument("--threads", type=int, default=None)
    ap.add_argument("--reference", action="store_true")
    ap.add_argument("--skip-trajectories", action="store_true")
    ap.add_argument("--skip-platoon", action="store_true")
    args = ap.parse_args()
    t0 = time.perf_counter()
    if not args.skip_trajectories:
        bench_trajectories(args)
    if not args.skip_platoon:
        bench_platoon(args)
    print(f"total wall {time.perf_counter() - t0:.1f} s")


if __name__ == "__main__":
    main()

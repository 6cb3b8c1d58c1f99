"""The paper's simulation experiments (sections 5–7) as table-in / table-out functions.

Each function runs one experiment of the stochastic model (sections 5-7) with the concept modules
(:mod:`~wavetime.model`, :mod:`~wavetime.ssa`, :mod:`~wavetime.wave`, :mod:`~wavetime.stats`)
and returns the tables the workflow writes, so each workflow script is a read–call–write:

* :func:`sqrt_n_experiment` — Fig. 9, the √n theorem (eq. 21–26);
* :func:`bottleneck_experiment` — Fig. 11 (c, d), the rubbernecking bottleneck (sec. 6.2);
* :func:`ssa_experiment` — Fig. 14, the SSA-type model's ξ (sec. 7).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import Any

import numpy as np
import pandas as pd

from ..errors import WavetimeInputError
from ..meta import derive_seed
from ..model import (
    Leader,
    StochasticNewellParams,
    simulate_bottleneck,
    simulate_platoon,
    speed_std_theory,
)
from ..results import TRAJECTORY_TABLE, columns, row
from ..ssa import (
    SSAParams,
    fit_speed_adaptation_pairs,
    simulate_ssa_pair,
    ssa_wave_travel_time_analysis,
)
from .analysis import pairs_of


def model_params(values: Mapping[str, float], l_veh_m: float = 5.0) -> StochasticNewellParams:
    """Build :class:`~wavetime.model.StochasticNewellParams` from a config mapping.

    Keys: ``vmax_mps, a_mps2, tau_s, sigma_tilde_s, s0_m, tau_tilde_max_s`` (Table 3 order).
    """
    keys = ("vmax_mps", "a_mps2", "tau_s", "sigma_tilde_s", "s0_m", "tau_tilde_max_s")
    return StochasticNewellParams(**{k: float(values[k]) for k in keys}, l_veh_m=l_veh_m)


def sqrt_n_experiment(
    params: StochasticNewellParams,
    *,
    n_followers: int,
    leader_speed_mps: float,
    duration_s: float,
    warmup_s: float,
    n_runs: int,
    seed: int,
    dt_s: float = 0.1,
) -> pd.DataFrame:
    """Speed std per car behind a constant-speed leader vs the analytical eq. 25–26 (Fig. 9).

    The platoon (leader = car 0, followers 1..N) starts in equilibrium; after ``warmup_s``
    the speed std of every car is measured two ways: across the ``n_runs`` independent runs
    at each time, averaged over time (``std_sim_mps`` — the theorem's STD(vₙ(t))), and over
    time within each run, averaged over runs (``std_sim_time_mps``, how the empirical
    σ_vn of Fig. 10 is measured). The analytical curve is STD(vₙ) = √n·w·σ̃ — eq. 25 with
    its factor w/τ kept (eq. 26 as printed drops it; :func:`wavetime.model.speed_std_theory`).

    Returns
    -------
    pandas.DataFrame
        ``car, std_sim_mps, std_sim_time_mps, std_theory_mps, ratio`` (ratio = sim/theory).
    """
    leader = Leader.constant(leader_speed_mps, duration_s)
    sim = simulate_platoon(
        leader, n_followers, params, n_runs=n_runs, seed=seed, dt_s=dt_s, duration_s=duration_s
    )
    keep = sim.time_s >= warmup_s
    v = sim.speed_mps[:, :, keep]  # (R, N+1, T)
    across_runs = v.std(axis=0).mean(axis=1)  # (N+1,)
    over_time = v.std(axis=2).mean(axis=0)
    cars = np.arange(n_followers + 1)
    theory = speed_std_theory(cars, params)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(theory > 0, across_runs / theory, np.nan)
    return pd.DataFrame(
        {
            "car": cars,
            "std_sim_mps": across_runs,
            "std_sim_time_mps": over_time,
            "std_theory_mps": theory,
            "ratio": ratio,
        }
    )


def bottleneck_experiment(
    params: StochasticNewellParams,
    *,
    case: str,
    p_rub: float,
    d_rub_mps2: float,
    h_rub_s: float,
    road_length_m: float,
    zone_start_frac: float,
    zone_length_m: float,
    density_veh_per_km: float,
    duration_s: float,
    output_dt_s: float,
    seed: int,
    dt_s: float = 0.1,
) -> tuple[pd.DataFrame, dict[str, Any]]:
    """The rubbernecking bottleneck of section 6.2 for one parameter set (Fig. 11 c or d).

    Returns the long-form trajectories (``case, vehicle_id, time_s, position_m, speed_mps,
    rubbernecking``) and a summary dict (vehicles entered/exited, share who rubbernecked,
    mean speed in and upstream of the zone) for the figure's caption and the scorecard.
    """
    sim = simulate_bottleneck(
        params,
        road_length_m=road_length_m,
        zone_start_frac=zone_start_frac,
        zone_length_m=zone_length_m,
        p_rub=p_rub,
        d_rub_mps2=d_rub_mps2,
        h_rub_s=h_rub_s,
        density_veh_per_km=density_veh_per_km,
        duration_s=duration_s,
        seed=seed,
        dt_s=dt_s,
        output_dt_s=output_dt_s,
    )
    traj = sim.to_frame()
    traj.insert(0, "case", case)
    zone0 = zone_start_frac * road_length_m
    upstream = traj[(traj["position_m"] < zone0) & (traj["time_s"] > duration_s / 3)]
    summary = {
        "case": case,
        "p_rub": p_rub,
        "d_rub_mps2": d_rub_mps2,
        "h_rub_s": h_rub_s,
        "n_entered": int(sim.n_entered),
        "n_exited": int(sim.n_exited),
        "share_rubbernecked": float(np.mean(sim.rubbernecked)) if len(sim.rubbernecked) else 0.0,
        "mean_speed_upstream_mps": float(upstream["speed_mps"].mean()),
        "share_stopped_upstream": float((upstream["speed_mps"] < 1.0).mean()),
    }
    return traj, summary


def ssa_experiment(
    pairs: Iterable[tuple[np.ndarray, np.ndarray, np.ndarray]],
    leader: tuple[np.ndarray, np.ndarray, np.ndarray],
    *,
    x0_m: float,
    v0_mps: float,
    bounds: Mapping[str, float],
    smooth_s: float,
    dt_s: float,
    seed: int,
    newell_kwargs: Mapping[str, Any],
    adf_kwargs: Mapping[str, Any],
) -> tuple[pd.DataFrame, dict[str, Any]]:
    """Fig. 14: fit the SSA-type model on real pairs, simulate a pair, analyse its ξ.

    1. ``pairs`` = ``(time_s, v_leader_mps, v_follower_mps)`` of real leader–follower pairs:
       λ and the delay τ by least squares of aₙ(t) = λ·Δvₙ(t − τ), the residual ζ as an OU
       process (:func:`wavetime.ssa.fit_speed_adaptation_pairs`);
    2. simulate a follower behind the recorded ``leader = (time_s, position_m, speed_mps)``
       (:func:`wavetime.ssa.simulate_ssa_pair`, safety and free-flow ``bounds``);
    3. calibrate Newell's w on the simulated pair and run the analysis steps' own τ̃ → ξ → ADF →
       Vasicek functions on it (:func:`wavetime.ssa.ssa_wave_travel_time_analysis`).

    Returns
    -------
    series
        ``time_s, v_leader_mps, v_follower_mps, spacing_m, tau_tilde_s, xi``.
    summary
        λ, τ, R², ζ's OU parameters, the SSA bounds, w, the ADF result and α, μ, σ of ξ.
    """
    fit = fit_speed_adaptation_pairs(list(pairs), dt_s=dt_s, smooth_s=smooth_s)
    params = SSAParams.from_fit(fit, **{k: float(v) for k, v in bounds.items()})
    t, xl, vl = leader
    sim = simulate_ssa_pair(xl, vl, params, dt_s=dt_s, seed=seed, x0_m=x0_m, v0_mps=v0_mps)
    res = ssa_wave_travel_time_analysis(
        sim, xl, t, None, dt_s, dict(adf_kwargs), newell_kwargs=dict(newell_kwargs)
    )
    series = pd.DataFrame(
        {
            "time_s": t,
            "v_leader_mps": vl,
            "v_follower_mps": sim["speed_mps"],
            "spacing_m": xl - sim["position_m"],
            "tau_tilde_s": res["tau_tilde_s"],
            "xi": res["xi"],
        }
    )
    summary = {
        "lambda_per_s": float(fit.lambda_per_s),
        "lag_s": float(fit.lag_s),
        "r2": float(fit.r2),
        "zeta_alpha_per_s": float(fit.zeta_alpha_per_s),
        "zeta_sigma": float(fit.zeta_sigma),
        "n_pairs": int(fit.n_pairs),
        "w_mps": float(res["w_mps"]),
        "n_obs": int(res["n_obs"]),
        "adf_stat": float(res["adf_stat"]),
        "p_value": float(res["p_value"]),
        "mean_reverting": bool(res["mean_reverting"]),
        "alpha_per_s": float(res["alpha_per_s"]),
        "mu": float(res["mu"]),
        "sigma": float(res["sigma"]),
        "vasicek_valid": bool(res["vasicek_valid"]),
        **{f"bound_{k}": float(v) for k, v in bounds.items()},
    }
    return series, summary


# --- calibrations of the stochastic model (Table 3 + Fig. 10, Figs. 12-13) ------------------


def _bounds(bounds: Mapping[str, Any]) -> dict[str, tuple[float, float]]:
    return {k: (float(v[0]), float(v[1])) for k, v in bounds.items()}


def _ga_calibration_kwargs(
    section: str,
    bounds: Mapping[str, Any],
    n_runs: int,
    ga: Mapping[str, Any],
    dt_s: float,
    l_veh_m: float,
    threads: int | None,
) -> dict[str, Any]:
    """The keyword arguments that eq. 27 (``calibrate_platoon``) and eq. 28-29
    (``calibrate_trajectory``) share, from their config section ``section``."""
    # lazy: the numba GA (~0.4 s), calibration jobs only
    from ..ga import GAConfig

    return {
        "bounds": _bounds(bounds),
        "n_runs": n_runs,
        "ga": GAConfig.from_mapping(ga, f"{section}.ga"),
        "dt_s": dt_s,
        "l_veh_m": l_veh_m,
        "threads": threads,
    }


def platoon_calibration_experiment(
    canons: list[pd.DataFrame],
    *,
    name: str,
    window_start_s: float,
    bounds: Mapping[str, Any],
    n_runs: int,
    ga: Mapping[str, Any],
    seed: int,
    dt_s: float,
    l_veh_m: float,
    threads: int | None = None,
) -> dict[str, pd.DataFrame]:
    """Table 3 + Fig. 10: one parameter set for all runs of a platoon data set (eq. 27).

    Each run's targets (speed std per vehicle, mean platoon length) are taken from
    ``window_start_s`` to the end (:func:`wavetime.calibration.platoon_targets`); the model
    is driven by the recorded leader (:func:`wavetime.calibration.calibrate_platoon`). Runs
    excluded at ingest (empty canonical tables) are left out, and so are runs eq. 27 cannot
    use (no sample after ``window_start_s``, a vehicle at constant speed in the window, ...:
    :func:`~wavetime.calibration.platoon_targets` refuses them), each with its reason.

    Returns
    -------
    dict
        ``table3`` (one row: ``set, vmax_mps, a_mps2, tau_s, sigma_tilde_s, s0_m,
        tau_tilde_max_s, w_mps, objective, n_runs_data, n_vehicles, n_evals``),
        ``std_profile``, ``length_series``, ``example`` (a simulated run, canonical table),
        ``left_out`` (one line per run left out, with its reason) and ``note`` (None, or,
        when no run is usable, the one-line reason; the tables are then empty).
    """
    # lazy: numba calibration code (~0.4 s), calibration jobs only
    from ..calibration import PARAM_NAMES, calibrate_platoon, platoon_targets

    runs, left_out = [], []
    for c in canons:
        if not len(c):  # a run excluded at ingest (reader.on_bad_input: exclude)
            left_out.append("a run excluded at ingest")
            continue
        t_end = float(c["time_s"].max())
        try:
            runs.append(platoon_targets(c, window=(window_start_s, t_end)))
        except WavetimeInputError as exc:  # this run cannot enter eq. 27; the others can
            left_out.append(f"run {c['run'].iloc[0]}: {exc}")
    if not runs:
        return _no_platoon_calibration(name, len(canons), window_start_s, left_out)
    res = calibrate_platoon(
        runs,
        seed=seed,
        **_ga_calibration_kwargs("platoon_calibration", bounds, n_runs, ga, dt_s, l_veh_m, threads),
    )
    table3: dict[str, Any] = {"set": name}
    table3.update({k: float(getattr(res, k)) for k in (*PARAM_NAMES, "w_mps")})
    table3.update(
        {
            "objective": float(res.objective),
            "n_runs_data": len(runs),
            "n_vehicles": ",".join(str(int(r["n_vehicles"])) for r in runs),
            "n_evals": int(res.n_evals),
        }
    )
    return {
        "table3": pd.DataFrame([table3]),
        "std_profile": res.std_profile,
        "length_series": res.length_series,
        "example": res.simulated_example,
        "left_out": left_out,
        "note": None,
    }


#: the columns of the platoon calibration's outputs (:func:`platoon_calibration_experiment`)
PLATOON_COLUMNS = {
    "table3": (
        "set",
        "vmax_mps",
        "a_mps2",
        "tau_s",
        "sigma_tilde_s",
        "s0_m",
        "tau_tilde_max_s",
        "w_mps",
        "objective",
        "n_runs_data",
        "n_vehicles",
        "n_evals",
    ),
    "std_profile": ("run", "vehicle", "speed_std_emp_mps", "speed_std_sim_mps"),
    "length_series": (
        "run",
        "time_s",
        "in_window",
        "platoon_length_emp_m",
        "platoon_length_sim_mean_m",
        "platoon_length_sim_q05_m",
        "platoon_length_sim_q95_m",
    ),
    "example": ("run", "vehicle", "time_s", "position_m", "speed_mps"),
}


def _no_platoon_calibration(
    name: str, n_runs: int, window_start_s: float, left_out: list[str]
) -> dict[str, Any]:
    """The outputs of a set with no run eq. 27 can use: empty tables and a one-line note."""
    note = (
        f"platoon_calibration set {name}: no run usable for eq. 27 (window from "
        f"{window_start_s:g} s), {n_runs} run(s) left out: " + "; ".join(left_out)
    )
    dtype: dict[str, Any] = {"set": object, "run": object, "n_vehicles": object}
    dtype |= {"in_window": bool, "vehicle": "int64", "n_runs_data": "int64", "n_evals": "int64"}
    out: dict[str, Any] = {
        key: pd.DataFrame({c: pd.Series([], dtype=dtype.get(c, float)) for c in cols})
        for key, cols in PLATOON_COLUMNS.items()
    }
    return out | {"left_out": left_out, "note": note}


def trajectory_calibration_run(
    canon: pd.DataFrame,
    *,
    bounds: Mapping[str, Any],
    n_runs: int,
    ga: Mapping[str, Any],
    seed: int,
    dt_s: float,
    l_veh_m: float,
    dataset: str,
    threads: int | None = None,
) -> pd.DataFrame:
    """Eq. 28–29 for every pair of one run: the model's parameters minimising the ARMPSE.

    Each pair's seed is ``derive_seed(seed, dataset, run, follower)``; within one pair all
    GA candidates share the same ``n_runs`` streams of normals (common random numbers).

    Returns one row per follower: ``run, follower, vmax_mps, a_mps2, tau_s, sigma_tilde_s,
    s0_m, tau_tilde_max_s, armpse, n_samples, n_evals, seed``.
    """
    # lazy: numba calibration code (~0.4 s), calibration jobs only
    from ..calibration import calibrate_trajectory, pair_trajectory_targets

    run = str(canon["run"].iloc[0]) if len(canon) else ""
    kwargs = _ga_calibration_kwargs(
        "trajectory_calibration", bounds, n_runs, ga, dt_s, l_veh_m, threads
    )
    rows = []
    for follower, _, _ in pairs_of(canon):
        targets = pair_trajectory_targets(canon, follower)
        s = derive_seed(seed, dataset, run, follower)
        res = calibrate_trajectory(targets, seed=s, **kwargs)
        rows.append({"run": run, "follower": int(follower), **row(res)})
    return pd.DataFrame(rows, columns=columns(TRAJECTORY_TABLE))


def pick_trajectory_examples(calib: pd.DataFrame, n: int = 2) -> pd.DataFrame:
    """The pairs Fig. 13 shows: the lowest-ARMPSE pair and the pair at the median ARMPSE.

    ``calib`` has ``dataset, run, follower, armpse`` (ties broken by dataset, run, follower).
    """
    c = calib.sort_values(["armpse", "dataset", "run", "follower"], kind="stable")
    c = c.reset_index(drop=True)
    picks = [0] + [len(c) // 2] if n >= 2 and len(c) > 1 else [0]
    return c.iloc[sorted(set(picks))].reset_index(drop=True)


def trajectory_band_frames(
    picks: pd.DataFrame,
    canons: Mapping[tuple[str, str], pd.DataFrame],
    *,
    n_runs: int,
    dt_s: float,
    l_veh_m: float,
    threads: int | None = None,
) -> pd.DataFrame:
    """Real vs simulated spacing and speed with the 5–95 % band for the picked pairs (Fig. 13).

    Re-simulates each pair with its calibrated parameters and its calibration seed, so the
    band is made of exactly the runs the ARMPSE was computed on.
    """
    # lazy: numba calibration code (~0.4 s), calibration jobs only
    from ..calibration import pair_trajectory_targets, simulate_trajectory_band

    parts = []
    for i, r in enumerate(picks.itertuples(index=False)):
        targets = pair_trajectory_targets(canons[(r.dataset, r.run)], int(r.follower))
        params = model_params(r._asdict(), l_veh_m)
        band = simulate_trajectory_band(
            targets, params, n_runs, int(r.seed), dt_s, l_veh_m=l_veh_m, threads=threads
        )
        band.insert(0, "panel", i)
        band.insert(1, "dataset", r.dataset)
        band.insert(2, "run", r.run)
        band.insert(3, "follower", int(r.follower))
        band["armpse"] = float(r.armpse)
        parts.append(band)
    return pd.concat(parts, ignore_index=True)

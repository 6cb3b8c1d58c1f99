"""Which process τ̃ follows, applied to whole runs and data sets (issue 17).

Per run (two batch steps): every τ̃ series (``run, follower, segment``) with its follower's
speed is passed to :func:`wavetime.tau_models.compare_series` (:func:`tau_models_run`: rows
of ``tau_models``, one per member), and the plain members are refitted at the other steps of
``steps_s`` with the smoothing span adopted at the main step held
(:func:`tau_models_steps_run`: the step-invariance rows). Per data set (after the gather):
the pooled fits, the "which process" table, the semivariograms and the step-invariance
summary.
"""

from __future__ import annotations

import dataclasses
import math
import re
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import pandas as pd

from ..meta import derive_seed
from ..results import TAU_MODELS_TABLE, TauModelFit
from ..stats import median_interval
from ..tau_models import compare_series, prepare_series, select, to_frame
from ..tau_models.fit import w_scale_sd
from ..tau_models.pooled_boot import MAX_WORK, REPS, pooled_compare
from ..tau_models.results import PooledFit
from ..tau_models.variogram import variogram_table

__all__ = [
    "STEP_COLUMNS",
    "WHICH_PARAMETERS",
    "fits_from_frame",
    "pooled_dataset",
    "step_invariance_table",
    "tau_models_run",
    "tau_models_steps_run",
    "tau_series",
    "tau_models_dataset",
    "variogram_dataset",
    "which_process_display",
    "which_process_table",
]

#: the step-invariance rows (``tau_models_steps``): the plain members at each step
STEP_COLUMNS = [
    "run",
    "follower",
    "segment",
    "model",
    "step_s",
    "alpha",
    "kappa",
    "sigma",
    "sigma_tau",
    "period_s",
    "n_obs",
    "selected",
    "valid",
    "status",
]
#: the parameters summarised in the "which process" table
WHICH_PARAMETERS = ("alpha", "kappa", "sigma", "sigma_tau", "tau_sd_s", "period_s")


def tau_series(
    wtt: pd.DataFrame, canon: pd.DataFrame | None = None
) -> dict[tuple[int, int], tuple[np.ndarray, np.ndarray | None]]:
    """``{(follower, segment): (τ̃, follower's speed or None)}`` of one run, on τ̃'s grid
    (the speed matched on the time rounded to 1 µs; NaN where the follower has none).

    numpy, not ``groupby``/``reindex``: pandas' per-group overhead was ~1.8 ms per NGSIM
    pair of 1-2 series (``benchmarks/bench_spine_steps.py``)."""
    speeds: dict[int, tuple[np.ndarray, np.ndarray]] = {}
    if canon is not None and len(canon):
        veh = canon["vehicle"].to_numpy()
        t_all = np.round(canon["time_s"].to_numpy(dtype=float), 6)
        v_all = canon["speed_mps"].to_numpy(dtype=float)
        for u in np.unique(veh):
            rows = np.flatnonzero(veh == u)
            order = np.argsort(t_all[rows], kind="stable")  # (vehicle, time) unique at ingest
            speeds[int(u)] = (t_all[rows][order], v_all[rows][order])
    fol = wtt["follower"].to_numpy()
    seg = wtt["segment"].to_numpy()
    tau_all = wtt["tau_tilde_s"].to_numpy(dtype=float)
    tw_all = wtt["time_s"].to_numpy(dtype=float)
    out = {}
    pairs = set(zip(fol.tolist(), seg.tolist(), strict=True))  # Python scalars: fast
    keys = sorted({(int(f), int(s)) for f, s in pairs})
    for f, s in keys:
        rows = np.flatnonzero((fol == f) & (seg == s))
        tau = tau_all[rows]
        v = None
        if f in speeds:
            t_c, v_c = speeds[f]
            tw = np.round(tw_all[rows], 6)
            i = np.minimum(np.searchsorted(t_c, tw), max(t_c.size - 1, 0))
            hit = t_c[i] == tw if t_c.size else np.zeros(tw.size, dtype=bool)
            v = np.where(hit, v_c[i] if t_c.size else np.nan, np.nan)
        out[(f, s)] = (tau, v)
    return out


def tau_models_run(
    wtt: pd.DataFrame,
    canon: pd.DataFrame | None,
    *,
    run: str,
    dt_s: float,
    step_s: float = 1.0,
    smoothing_s: float | str = "auto",
    min_obs: int = 30,
    speed: bool = True,
    newell: pd.DataFrame | None = None,
) -> pd.DataFrame:
    """The model comparison of every τ̃ series of one run.

    Parameters
    ----------
    wtt, canon
        The run's τ̃ table (``time_s, follower, segment, tau_tilde_s``) and canonical table
        (for the followers' speeds; None or ``speed=False``: no ``+speed`` members).
    run, dt_s
        Run name and data step [s].
    step_s, smoothing_s, min_obs
        Passed to :func:`wavetime.tau_models.compare_series`.
    newell
        The run's calibration (``follower, w_low_mps, w_high_mps``): σ's intervals then
        include the uncertainty of τ̃'s scale from the pair's 95 % w interval
        (:func:`wavetime.tau_models.fit.w_scale_sd` at the follower's mean speed over the
        series); None: conditional on τ̃.

    Returns
    -------
    pandas.DataFrame
        :data:`wavetime.results.TAU_MODELS_TABLE` rows.
    """
    w_ends: dict[int, tuple[float, float]] = {}
    if newell is not None and len(newell):
        # the three columns as lists, zipped: a frame selection + itertuples cost ~2 ms per
        # NGSIM pair (benchmarks/bench_spine_steps.py)
        cols = [newell[c].tolist() for c in ("follower", "w_low_mps", "w_high_mps")]
        for f, lo, hi in zip(*cols, strict=True):
            w_ends[int(f)] = (float(lo), float(hi))
    rows: list[TauModelFit] = []
    for (f, s), (tau, v) in tau_series(wtt, canon).items():
        lab = {"run": run, "follower": f, "segment": s}
        sd = 0.0
        if f in w_ends and v is not None and np.any(np.isfinite(v[np.isfinite(tau)])):
            sd = w_scale_sd(*w_ends[f], float(np.nanmean(v[np.isfinite(tau)])))
        rows += compare_series(
            tau,
            dt_s,
            step_s=step_s,
            speed_mps=v if speed else None,
            smoothing_s=smoothing_s,
            min_obs=min_obs,
            labels=lab,
            scale_sd=sd,
        )
    return to_frame(rows, TAU_MODELS_TABLE)


def tau_models_steps_run(
    wtt: pd.DataFrame,
    fits: pd.DataFrame,
    *,
    run: str,
    dt_s: float,
    steps_s: Sequence[float] = (0.5, 1.0, 2.0),
    min_obs: int = 30,
) -> pd.DataFrame:
    """Step invariance: the plain members of every series of one run at each of ``steps_s``,
    with the smoothing span adopted by the comparison (``fits``, this run's ``tau_models``
    rows) held; at the comparison's own step its rows are reused (reselected without the
    speed members).

    Returns
    -------
    pandas.DataFrame
        :data:`STEP_COLUMNS` rows.
    """
    # only the columns the selection and the step rows read (40 -> 15 column reads)
    by = fits_from_frame(fits, _STEP_READS) if len(fits) else {}
    rows: list[tuple[Any, ...]] = []
    for (f, s), (tau, _) in tau_series(wtt).items():
        main = by.get((run, f, s), [])
        span = main[0].smoothing_s if main else 0.0
        lab = {"run": run, "follower": f, "segment": s}
        for st in steps_s:
            plain = [x for x in main if "+" not in x.model]
            if plain and abs(st - plain[0].step_s) < 1e-9:
                at = select(plain)
            else:
                at = compare_series(
                    tau, dt_s, step_s=st, smoothing_s=span, min_obs=min_obs, labels=lab
                )
            rows += [tuple(getattr(x, c) for c in STEP_COLUMNS) for x in at]
    return pd.DataFrame.from_records(rows, columns=STEP_COLUMNS)


#: the ``tau_models`` columns :func:`tau_models_steps_run` reads back (:data:`STEP_COLUMNS`,
#: and what :func:`wavetime.tau_models.select` and the span need)
_STEP_READS = tuple(dict.fromkeys([*STEP_COLUMNS, "loglik", "aicc", "smoothing_s"]))


def fits_from_frame(
    df: pd.DataFrame, only: Sequence[str] | None = None
) -> dict[tuple[str, int, int], list[TauModelFit]]:
    """The rows of a ``tau_models`` table back as result objects, per series (``only``: just
    these columns, the other fields at their defaults)."""
    names = {f.name for f in dataclasses.fields(TauModelFit)}
    if only is not None:
        names &= set(only)
    cols = [c for c in df.columns if c in names]
    out: dict[tuple[str, int, int], list[TauModelFit]] = {}
    # the columns as Python lists, zipped: half of to_dict("records") per run (itertuples
    # is slower still: one iloc per column)
    for rec in zip(*[df[c].tolist() for c in cols], strict=True):
        kw = dict(zip(cols, rec, strict=True))
        key = (str(kw["run"]), int(kw["follower"]), int(kw["segment"]))
        out.setdefault(key, []).append(TauModelFit(**kw))
    return out


def _prepared(
    series: Mapping[tuple[str, int, int], np.ndarray],
    fits: Mapping[tuple[str, int, int], list[TauModelFit]],
    *,
    dt_s: float,
    step_s: float,
) -> tuple[list[Any], list[list[TauModelFit]]]:
    prepared, fit_lists = [], []
    for key, tau in series.items():
        rows = fits.get(key)
        if not rows or not any(math.isfinite(r.loglik) for r in rows):
            continue
        s, status = prepare_series(tau, dt_s, step_s, None, rows[0].smoothing_s)
        if status == "ok":
            prepared.append(s)
            fit_lists.append(rows)
    return prepared, fit_lists


def pooled_dataset(
    series: Mapping[tuple[str, int, int], np.ndarray],
    fits: Mapping[tuple[str, int, int], list[TauModelFit]],
    *,
    dt_s: float,
    step_s: float,
    group: str,
    reps: int = REPS,
    seed: int = 0,
    max_work: int = MAX_WORK,
) -> pd.DataFrame:
    """The pooled fits of a data set's series (each with its adopted smoothing span), chosen
    across κ = 0 by the parametric bootstrap of :mod:`wavetime.tau_models.pooled_boot`
    (``reps`` replicates drawn from ``seed``, at most ``max_work`` replicates × samples)."""
    prepared, _ = _prepared(series, fits, dt_s=dt_s, step_s=step_s)
    rows = pooled_compare(prepared, group=group, reps=reps, seed=seed, max_work=max_work)
    return to_frame(rows, PooledFit)


def variogram_dataset(
    series: Mapping[tuple[str, int, int], np.ndarray],
    fits: Mapping[tuple[str, int, int], list[TauModelFit]],
    *,
    dt_s: float,
    step_s: float,
    n_boot: int,
    seed: int,
    dataset: str,
) -> pd.DataFrame:
    """:func:`wavetime.tau_models.variogram.variogram_table` of a data set."""
    prepared, fit_lists = _prepared(series, fits, dt_s=dt_s, step_s=step_s)
    if not prepared:
        return pd.DataFrame()
    return variogram_table(
        [s.y for s in prepared],
        fit_lists,
        step_s=step_s,
        dt_s=dt_s,
        n_boot=n_boot,
        seed=seed,
        dataset=dataset,
    )


def which_process_table(
    fits: pd.DataFrame, pooled: pd.DataFrame, *, dataset: str, n_boot: int, seed: int
) -> pd.DataFrame:
    """Per data set: the share of series each member wins, the winner's parameter medians
    with percentile-bootstrap intervals (resampling series), and the pooled fits.

    Returns
    -------
    pandas.DataFrame
        ``dataset, kind ("series" | "pooled"), model, n_series, n_won, share`` and
        ``{p}, {p}_low, {p}_high`` for p in :data:`WHICH_PARAMETERS` (series rows: the median
        over the series the member wins, with its 95 % bootstrap interval; pooled rows: the
        pooled estimate, its Wald interval where there is one), ``aicc`` (pooled), ``valid``,
        and the pooled κ = 0 test ``lr, lr_p, rule`` (:mod:`wavetime.tau_models.pooled_boot`;
        NaN / empty on series rows).
    """
    sel = fits[fits["selected"].astype(bool)]
    n = int(len(sel))
    rows = []
    models = list(dict.fromkeys(fits["model"].tolist()))
    for k, m in enumerate(models):
        won = sel[sel["model"] == m]
        row: dict[str, Any] = {
            "dataset": dataset,
            "kind": "series",
            "model": m,
            "n_series": n,
            "n_won": int(len(won)),
            "share": len(won) / n if n else math.nan,
        }
        for j, p in enumerate(WHICH_PARAMETERS):
            ci = median_interval(won[p].to_numpy(dtype=float), n_boot, seed + 10 * k + j)
            row.update({p: ci.median, f"{p}_low": ci.low, f"{p}_high": ci.high})
        row.update(
            aicc=math.nan, valid=bool(won["valid"].astype(bool).all()) if len(won) else False
        )
        row.update(lr=math.nan, lr_p=math.nan, rule="")
        rows.append(row)
    for rec in pooled.to_dict("records"):
        row = {
            "dataset": dataset,
            "kind": "pooled",
            "model": rec["model"],
            "n_series": int(rec["n_series"]),
            "n_won": int(bool(rec["selected"])),
            "share": math.nan,
        }
        for p in WHICH_PARAMETERS:
            row[p] = rec.get(p, math.nan)
            row[f"{p}_low"] = rec.get(f"{p}_low", math.nan)
            row[f"{p}_high"] = rec.get(f"{p}_high", math.nan)
        row.update(aicc=rec["aicc"], valid=bool(rec["valid"]))
        # the pooled κ = 0 test that decided iou against ouf (tau_models.pooled_boot)
        row.update(
            lr=rec.get("lr", math.nan), lr_p=rec.get("lr_p", math.nan), rule=rec.get("rule", "")
        )
        rows.append(row)
    return pd.DataFrame(rows)


def step_invariance_table(steps: pd.DataFrame, *, dataset: str) -> pd.DataFrame:
    """Median and interquartile range over valid series of each plain member's rates and σ at
    each step: a model that describes the data gives rates that do not move with the step."""
    rows = []
    ok = steps[steps["valid"].astype(bool)]
    for (m, st), g in ok.groupby(["model", "step_s"], sort=True):
        row: dict[str, Any] = {
            "dataset": dataset,
            "model": m,
            "step_s": float(st),
            "n_valid": int(len(g)),
        }
        for p in ("alpha", "kappa", "sigma", "sigma_tau"):
            v = g[p].to_numpy(dtype=float)
            v = v[np.isfinite(v)]
            q = np.quantile(v, [0.25, 0.5, 0.75]) if v.size else [math.nan] * 3
            row.update({p: float(q[1]), f"{p}_q25": float(q[0]), f"{p}_q75": float(q[2])})
        rows.append(row)
    return pd.DataFrame(rows)


def _boundary_cell(r: Mapping[str, Any]) -> str:
    """The pooled κ = 0 test of a which-process row: ``LR …, p …`` (bootstrap; with ``on k of
    N series`` when it ran on a subsample, over the budget), or ``AICc`` when it did not run;
    ``–`` for a per-series row (their test is per series)."""
    if r.get("kind") != "pooled":
        return "–"
    lr, p = r.get("lr", math.nan), r.get("lr_p", math.nan)
    if isinstance(p, float) and math.isfinite(p):
        part = re.search(r"subsample of (\d+ of \d+) series", str(r.get("rule", "")))
        return f"LR {lr:.3g}, bootstrap p {p:.2g}" + (f" on {part[1]} series" if part else "")
    return "not run: AICc"


def which_process_display(which: pd.DataFrame) -> pd.DataFrame:
    """The "which process τ̃ follows" table as printed: one row per data set and member that
    wins a series (and the pooled fits), the share won and the medians with their intervals."""

    def cell(r: Mapping[str, Any], p: str) -> str:
        v, lo, hi = r[p], r[f"{p}_low"], r[f"{p}_high"]
        if not (isinstance(v, float) and math.isfinite(v)):
            return "–"
        if isinstance(lo, float) and math.isfinite(lo) and math.isfinite(hi):
            return f"{v:.3g} [{lo:.3g}, {hi:.3g}]"
        return f"{v:.3g}"

    rows = {}
    for r in which.to_dict("records"):
        if r["kind"] == "series" and not r["n_won"]:
            continue
        won = (
            f"{r['n_won']} of {r['n_series']}"
            if r["kind"] == "series"
            else ("selected" if r["n_won"] else f"AICc {r['aicc']:.1f}")
        )
        label = f"{r['dataset']}: {r['model']}" + (" (pooled)" if r["kind"] == "pooled" else "")
        rows[label] = {
            "won": won,
            "alpha (1/s)": cell(r, "alpha"),
            "kappa (1/s)": cell(r, "kappa"),
            "sigma": cell(r, "sigma"),
            "period (s)": cell(r, "period_s"),
            "sd of tau~ (s)": cell(r, "tau_sd_s"),
            "kappa = 0 test": _boundary_cell(r),
        }
    return pd.DataFrame.from_dict(rows, orient="index")


def tau_models_dataset(
    fits: pd.DataFrame,
    steps: pd.DataFrame,
    series: Mapping[tuple[str, int, int], np.ndarray],
    *,
    dataset: str,
    dt_s: float,
    step_s: float,
    n_boot: int,
    variogram_boot: int,
    seed: int,
    pooled_boot: int = REPS,
    pooled_boot_max_work: int = MAX_WORK,
) -> dict[str, pd.DataFrame]:
    """The data-set tables of the comparison: ``which`` (:func:`which_process_table`, with the
    pooled fits), ``pooled`` (:func:`pooled_dataset`: ``pooled_boot`` replicates of the κ = 0
    test, seeded by ``derive_seed(seed, "tau_pooled", dataset)``, within
    ``pooled_boot_max_work``), ``variogram`` (:func:`variogram_dataset`) and ``steps``
    (:func:`step_invariance_table`). ``series``: the data set's τ̃ by (run, follower, segment)."""
    objs = fits_from_frame(fits)
    pooled = pooled_dataset(
        series,
        objs,
        dt_s=dt_s,
        step_s=step_s,
        group=dataset,
        reps=pooled_boot,
        seed=derive_seed(seed, "tau_pooled", dataset),
        max_work=pooled_boot_max_work,
    )
    return {
        "which": which_process_table(fits, pooled, dataset=dataset, n_boot=n_boot, seed=seed),
        "pooled": pooled,
        "variogram": variogram_dataset(
            series,
            objs,
            dt_s=dt_s,
            step_s=step_s,
            n_boot=variogram_boot,
            seed=seed + 1,
            dataset=dataset,
        ),
        "steps": step_invariance_table(steps, dataset=dataset),
    }

"""The models of issue 19 and their parameters, estimated from the *other* runs.

For a held-out run, :func:`estimate_models` builds each model from the runs of the same data
set other than it (leave-one-run-out) - its fits (``newell.parquet``, ``ou_robust.parquet``,
``tau_models.parquet``) and its recorded platoons:

* ``paper`` - the stochastic Newell model (eq. 17-20) with the paper's Table 3, nothing fitted;
* ``paper_fitted`` - the same model with tau, w from the Newell fits (medians over the other
  runs' pairs) and ``sigma~ = sigma / sqrt(2 alpha)`` (eq. A11) from the robust ``iou`` fit
  (median over the valid series);
* ``tau_model`` - the same, tau~ following the member of issue 17's comparison selected most
  often on the other runs (``tau_models.parquet``; its parameters the medians over that member's
  valid rows). Without ``tau_models.parquet`` the exact ``iou`` process with the robust fit's
  alpha, sigma (the note says so). Its rows are named ``tau_model`` whatever the member, so
  that the held-out runs of a data set form one row of the tables even where the other runs
  select different members (Vicolungo: ``ouf`` for one, ``iou`` for the other); the member
  of each held-out run is the ``process`` column of the parameters table;
* ``laval`` - Laval, Toth & Zhou (2014) (:mod:`wavetime.model.laval`): tau, w as above,
  ``u = vmax``, (beta, sigma~) by :func:`wavetime.model.estimate_laval` on the other runs'
  free-flow steps (time headway above ``laval_free_headway_s`` and the Newell bound not
  binding; with too few, Laval et al.'s published values);
* ``laval_published`` - the same with Laval et al.'s own beta = 0.07 1/s, sigma~ = 0.11 (the
  estimate above is sensitive to what counts as free flow, and platoon data have little);
* ``newell`` - deterministic Newell with the fitted (tau, w): ``sigma~ = 0``, tau~ fixed at the
  pair's initial wave travel time (the floor).

**Choices (documented, tested).**

* Fitted variants share the data's free-branch parameters: ``vmax = 1.1 x`` the highest
  recorded speed (the Newell calibration's default), ``a`` (eq. 20) the 98 % quantile of
  ``(v(t + 1 s) - v(t)) / (1 - v/vmax)`` over accelerating samples of the other runs' followers
  (clipped to [0.1, 10] m/s^2), so eq. 17 does not hold back a follower the data show
  accelerating faster than Table 3's 0.5 m/s^2.
* The model ties ``w tau = L_veh + s0 > L_veh``; where the fitted jam spacing ``w tau`` is
  shorter than ``L_veh`` (the data's w sits on its lower bound), the vehicle length used is
  ``0.9 w tau`` (so ``tau~_min = L/w`` stays below tau).
* ``tau~_max`` of the fitted variants: the larger of Table 3's 2.5 s and 1.25 x the 99.5 %
  quantile of ``(x_{n-1}(t) - x_n(t + tau)) / w`` (the wave travel time eq. 18 implies) over
  the other runs' pairs, so the bound does not clip the data's own following.
* Every model starts each follower from its recorded position and speed at the first sample;
  tau~_0 is the wave travel time of that state (``simulate_chain``). A tau~ process with a
  mean reverts to the pair's tau~_0 (the mean is pair-specific: Newell's tau spans 0.7-1.7 s
  within one run), not to a pooled value.
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pandas as pd

from ..model import (
    LavalParams,
    StochasticNewellParams,
    TauProcess,
    estimate_laval,
)
from ..paper_values import PAPER_TABLE3
from ._results import ModelParams
from .platoons import Platoon
from .settings import PredictionSettings


@dataclass(frozen=True)
class ModelSpec:
    """One model ready to simulate: Newell parameters, tau~ law or Laval's free branch."""

    name: str
    params: StochasticNewellParams
    process: TauProcess | None = None
    laval: LavalParams | None = None
    note: str = ""

    def record(self, run: str) -> ModelParams:
        """The parameters as a :class:`ModelParams` row."""
        p, pr, lv = self.params, self.process, self.laval
        kind = "laval" if lv is not None else (pr.kind if pr is not None else "walk")
        if kind == "walk" and p.sigma_tilde_s == 0:
            kind = "none"
        sig = math.nan
        if pr is not None:
            sig = pr.sigma_tau if pr.kind == "ou" else pr.sigma
        return ModelParams(
            run,
            self.name,
            p.tau_s,
            p.w_mps,
            p.l_veh_m,
            p.tau_tilde_max_s,
            lv.u_mps if lv is not None else p.vmax_mps,
            p.a_mps2,
            p.sigma_tilde_s,
            kind,
            pr.alpha if pr is not None else math.nan,
            pr.kappa if pr is not None else math.nan,
            sig,
            lv.beta_per_s if lv is not None else math.nan,
            lv.sigma_tilde if lv is not None else math.nan,
            self.note,
        )


def _interp_at(t: np.ndarray, x: np.ndarray, tq: np.ndarray) -> np.ndarray:
    return np.interp(tq, t, x)


def _implied_tau_tilde(p: Platoon, tau: float, w: float) -> np.ndarray:
    """``(x_{n-1}(t) - x_n(t + tau)) / w`` over every pair and sample with ``t + tau`` recorded."""
    t = p.time_s
    tq = t[t + tau <= t[-1]]
    out = [
        (_interp_at(t, p.position_m[i - 1], tq) - _interp_at(t, p.position_m[i], tq + tau)) / w
        for i in range(1, p.n_vehicles)
    ]
    return np.concatenate(out) if out else np.empty(0)


def _accel_ratio(p: Platoon, vmax: float) -> np.ndarray:
    lag = max(1, round(1.0 / p.dt_s))
    v = p.speed_mps[1:]
    dv = (v[:, lag:] - v[:, :-lag]) / (lag * p.dt_s)
    v0 = v[:, :-lag]
    keep = (dv > 0) & (v0 < 0.95 * vmax)
    return (dv[keep] / (1.0 - v0[keep] / vmax)).ravel()


def _free_steps(
    p: Platoon, tau: float, newell: pd.DataFrame, margin: float, headway_s: float
) -> tuple[np.ndarray, np.ndarray]:
    """Step displacements on the free branch and the speed before each (Laval estimation)."""
    t = p.time_s
    nodes = np.arange(tau, t[-1] - tau + 1e-9, tau)
    xis, vs = [], []
    for i in range(1, p.n_vehicles):
        row = newell[newell["follower"] == i + 1]
        if row.empty:
            continue
        delta = float(row["delta_m"].iloc[0])
        xf = _interp_at(t, p.position_m[i], nodes)
        xf_next = _interp_at(t, p.position_m[i], nodes + tau)
        xf_prev = _interp_at(t, p.position_m[i], nodes - tau)
        xl = _interp_at(t, p.position_m[i - 1], nodes)
        bound = xl - delta
        speed = np.maximum((xf - xf_prev) / tau, 0.1)
        free = (xf_next < bound - margin) & ((xl - xf) / speed > headway_s)
        xis.append((xf_next - xf)[free])
        vs.append(((xf - xf_prev) / tau)[free])
    if not xis:
        return np.empty(0), np.empty(0)
    return np.concatenate(xis), np.concatenate(vs)


def _median(df: pd.DataFrame, col: str) -> float:
    v = pd.to_numeric(df[col], errors="coerce").to_numpy(dtype=float)
    v = v[np.isfinite(v)]
    return float(np.median(v)) if v.size else math.nan


def _tau_member(tau_models: pd.DataFrame | None, robust: pd.DataFrame) -> tuple[TauProcess, str]:
    """The selected member of issue 17 on these rows and its median parameters."""
    if tau_models is not None and not tau_models.empty:
        valid = tau_models[tau_models["valid"].astype(bool)].copy()
        # a '+speed' member is its process plus a regressor on the speed, which the model
        # cannot carry: its process parameters stand for it
        valid["model"] = valid["model"].astype(str).str.split("+").str[0]
        sel = valid[valid["selected"].astype(bool)]
        if not sel.empty:
            member = Counter(sel["model"]).most_common(1)[0][0]
            rows = valid[valid["model"] == member]
            kw = {}
            if member == "ouf" and "period_s" in rows.columns:
                # real and complex roots do not mix in a median: the larger group speaks
                cplx = np.isfinite(pd.to_numeric(rows["period_s"], errors="coerce"))
                rows = rows[cplx] if 2 * int(cplx.sum()) > len(rows) else rows[~cplx]
                if 2 * int(cplx.sum()) > len(cplx):
                    kw["period_s"] = _median(rows, "period_s")
            for name in ("alpha", "kappa", "sigma", "sigma_tau"):
                kw[name] = _median(rows, name)
            need = {"iou": ("alpha", "sigma"), "ou": ("kappa", "sigma_tau")}.get(
                member, ("alpha", "kappa", "sigma")
            )
            if member in ("iou", "ou", "ouf") and all(math.isfinite(kw[k]) for k in need):
                n = int(sel["model"].eq(member).sum())
                extra = {"period_s": kw["period_s"]} if "period_s" in kw else {}
                return (
                    TauProcess(member, **{k: kw[k] for k in need}, **extra),
                    f"tau_models: {member} selected for {n} of {len(sel)} series",
                )
    ok = robust[robust["valid"].astype(bool)]
    return (
        TauProcess("iou", alpha=_median(ok, "alpha"), sigma=_median(ok, "sigma")),
        "tau_models.parquet absent or without a usable member: the robust iou fit",
    )


def estimate_models(
    others: Sequence[Platoon],
    newell: pd.DataFrame,
    robust: pd.DataFrame,
    tau_models: pd.DataFrame | None,
    settings: PredictionSettings,
) -> list[ModelSpec]:
    """The models of :data:`~wavetime.prediction.settings.MODEL_NAMES` (module docstring).

    Parameters
    ----------
    others
        The platoons of the runs used for estimation (not the held-out one).
    newell, robust, tau_models
        Those runs' rows of ``newell.parquet``, ``ou_robust.parquet`` and
        ``tau_models.parquet`` (None when absent).
    settings
        The prediction settings.
    """
    lv = settings.l_veh_m
    paper = StochasticNewellParams(**PAPER_TABLE3, l_veh_m=lv)
    tau, w = _median(newell, "tau_s"), _median(newell, "w_mps")
    vmax = 1.1 * max(float(p.speed_mps.max()) for p in others)
    acc = np.concatenate([_accel_ratio(p, vmax) for p in others])
    a = float(np.clip(np.quantile(acc, 0.98), 0.1, 10.0)) if acc.size else PAPER_TABLE3["a_mps2"]
    l_veh = min(lv, 0.9 * w * tau)
    implied = np.concatenate([_implied_tau_tilde(p, tau, w) for p in others])
    ttmax = max(PAPER_TABLE3["tau_tilde_max_s"], 1.25 * float(np.quantile(implied, 0.995)))
    ok = robust[robust["valid"].astype(bool)]
    sig_tilde = float(np.median(ok["sigma"] / np.sqrt(2.0 * ok["alpha"]))) if len(ok) else 0.0

    def newell_params(sigma_tilde: float) -> StochasticNewellParams:
        return StochasticNewellParams(
            vmax, a, tau, sigma_tilde, w * tau - l_veh, ttmax, l_veh_m=l_veh
        )

    process, note = _tau_member(tau_models, robust)
    xi, v = [], []
    for p in others:
        rows = newell[newell["run"].astype(str) == p.run]
        x1, v1 = _free_steps(p, tau, rows, settings.laval_margin_m, settings.laval_free_headway_s)
        xi.append(x1)
        v.append(v1)
    fit = estimate_laval(
        np.concatenate(xi), np.concatenate(v), tau, vmax, min_steps=settings.laval_min_steps
    )
    fitted = f"tau, w: medians of {len(newell)} Newell fits"
    specs = {
        "paper": ModelSpec("paper", paper, note="Table 3"),
        "paper_fitted": ModelSpec(
            "paper_fitted",
            newell_params(sig_tilde),
            note=f"{fitted}; sigma~ = median sigma/sqrt(2 alpha) of {len(ok)} iou fits",
        ),
        "tau_model": ModelSpec("tau_model", newell_params(0.0), process, note=note),
        "laval": ModelSpec(
            "laval",
            newell_params(0.0),
            laval=fit.params,
            note=f"{fitted}; beta, sigma~: {fit.status} ({fit.n_steps} free steps)",
        ),
        "laval_published": ModelSpec(
            "laval_published",
            newell_params(0.0),
            laval=LavalParams(vmax),
            note=f"{fitted}; beta, sigma~: Laval et al. (2014) as published",
        ),
        "newell": ModelSpec("newell", newell_params(0.0), note=f"{fitted}; deterministic"),
    }
    return [specs[m] for m in settings.models]

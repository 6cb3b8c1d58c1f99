"""Estimator results as frozen dataclasses, and the output tables built from their fields.

Every core estimator returns one of the dataclasses below (as statsmodels' ``ADFuller``-style
results and arch's ``ADF`` do) instead of a dict; each field carries its unit and meaning in
its metadata (:func:`col`). The output tables (:data:`TABLES`: the canonical and τ̃ tables,
``newell``, ``adf``, ``vasicek``, ``ou_robust``, ``adequacy``, ``stochastic_calibration``,
``tau_models``) are
:class:`Table` layouts assembled from those fields plus a few table-level columns, so a table's
column names (:func:`columns`) and units (:func:`units`, the batch tables' Parquet ``units``
metadata) are written once, here; ``docs/DESIGN.md``'s output-contract tables are checked
against them by ``tests/test_results.py``. :func:`row` turns a result into a table row.

This module imports nothing heavier than the standard library, so the workflow layer can read
the layouts without importing numba, statsmodels or matplotlib.

On the columns of the tables that record units (canonical, τ̃, newell, ou_robust) only the
units their metadata always carried are set (so the outputs keep their bytes); there, a field
without a unit has ``""`` and its meaning gives the unit in brackets.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import MISSING, dataclass, field
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:  # types only: no pandas / numpy import at run time
    import numpy as np
    import pandas as pd

    from .model.params import StochasticNewellParams

__all__ = [
    "ADFTest",
    "Column",
    "IntegratedOUFit",
    "LjungBoxTest",
    "MedianInterval",
    "NewellFit",
    "PlatoonFit",
    "SpeedAdaptationFit",
    "SpeedAdaptationPoolFit",
    "StationarityAgreement",
    "Table",
    "TauModelFit",
    "TauPooledFit",
    "TrajectoryFit",
    "VasicekFit",
    "WaveSpeedIdentification",
    "ADEQUACY_TABLE",
    "ADF_TABLE",
    "CANONICAL_TABLE",
    "NEWELL_TABLE",
    "ROBUST_TABLE",
    "TAU_MODELS_TABLE",
    "TRAJECTORY_TABLE",
    "VASICEK_TABLE",
    "WTT_TABLE",
    "TABLES",
    "LJUNG_BOX_RENAME",
    "SERIES_KEY",
    "col",
    "columns",
    "from_fields",
    "row",
    "units",
]


def col(unit: str = "", doc: str = "", *, table: bool = True, default: Any = MISSING) -> Any:
    """A result field with its unit and meaning (``table=False``: never a table column;
    ``default``: the field's default, for results filled in steps)."""
    return field(default=default, metadata={"unit": unit, "doc": doc, "table": table})


@dataclass(frozen=True)
class Column:
    """One column of an output table: its name, unit (``""`` if none) and meaning."""

    name: str
    unit: str = ""
    doc: str = ""


def from_fields(
    cls: type,
    *names: str,
    drop: Sequence[str] = (),
    rename: Mapping[str, str] | None = None,
) -> tuple[Column, ...]:
    """The columns of result class ``cls``: the named fields, or (no names) every field meant
    for a table, in field order, less ``drop``; ``rename`` maps a field to its column name."""
    by_name = {f.name: f for f in dataclasses.fields(cls)}
    unknown = [n for n in (*names, *drop, *(rename or {})) if n not in by_name]
    if unknown:
        raise ValueError(f"{cls.__name__} has no field(s) {unknown}")
    picked = (
        [by_name[n] for n in names]
        if names
        else [f for f in by_name.values() if f.metadata.get("table", True)]
    )
    new = dict(rename or {})
    return tuple(
        Column(new.get(f.name, f.name), f.metadata.get("unit", ""), f.metadata.get("doc", ""))
        for f in picked
        if f.name not in drop
    )


@dataclass(frozen=True)
class Table:
    """The layout of one output table: its file name and its columns, in order."""

    name: str
    parts: tuple[Column, ...]

    @classmethod
    def of(cls, name: str, *parts: Column | Iterable[Column]) -> Table:
        """The table ``name`` of the columns ``parts`` (columns or groups of them), in order;
        a name twice is an error."""
        flat: list[Column] = []
        for p in parts:
            flat.extend([p] if isinstance(p, Column) else p)
        names = [c.name for c in flat]
        if len(set(names)) != len(names):
            raise ValueError(f"{name}: duplicate columns in {names}")
        return cls(name, tuple(flat))


def columns(layout: type | Table) -> list[str]:
    """Column names of a :class:`Table`, or of a result class (its table fields)."""
    cols = layout.parts if isinstance(layout, Table) else from_fields(layout)
    return [c.name for c in cols]


def units(layout: type | Table) -> dict[str, str]:
    """``{column: unit}`` of the columns that have a unit (the Parquet ``units`` metadata)."""
    cols = layout.parts if isinstance(layout, Table) else from_fields(layout)
    return {c.name: c.unit for c in cols if c.unit}


def row(result: Any, rename: Mapping[str, str] | None = None) -> dict[str, Any]:
    """The fields of a result dataclass as ``{column: value}`` (one table row's worth; the
    caller keeps the columns of its :class:`Table`), fields renamed by ``rename``."""
    new = dict(rename or {})
    return {new.get(f.name, f.name): getattr(result, f.name) for f in dataclasses.fields(result)}


# ------------------------------------------------------------------ Newell (section 3.2)


@dataclass(frozen=True)
class NewellFit:
    """Newell's ``(tau, w)`` of one pair by GA on eq. 6
    (:func:`wavetime.newell.calibrate_newell`)."""

    tau_s: float = col("s", "time shift τ of eq. 1-3, best of the GA starts")
    w_mps: float = col("m/s", "wave speed w, best start")
    delta_m: float = col("m", "jam spacing δ = τ·w")
    rmspe: float = col("eq. 6 as printed", "spacing RMSPE of eq. 6 at the best start")
    tau_s_spread: float = col(doc="max - min of τ over the starts [s]")
    w_mps_spread: float = col(doc="max - min of w over the starts [m/s]")
    rmspe_spread: float = col(doc="max - min of eq. 6 over the starts")
    n_starts: int = col(doc="independent GA runs")
    n_evals: int = col(doc="objective evaluations, all starts")
    collapsed: bool = col(doc="some start ended with a collapsed population")
    vmax_mps: float = col("m/s", "free-flow speed of eq. 2 used (not calibrated)", table=False)


@dataclass(frozen=True)
class WaveSpeedIdentification:
    """How well eq. 6 identifies w for one pair
    (:func:`wavetime.wave_speed.w_identification`)."""

    w_low_mps: float = col("m/s, 95 % profile-likelihood interval of w", "interval's low end")
    w_high_mps: float = col("m/s", "interval's high end")
    w_at_bound: bool = col(doc="w within 0.1 % of the search range's end")
    m_eff: float = col("effective number of independent spacing errors", "of eq. 6's errors")
    tau_int_samples: float = col(doc="integrated autocorrelation time [samples]", table=False)
    profile: dict[str, np.ndarray] = col(doc="the w_profile arrays, for pooling", table=False)


# ------------------------------------------------------------------ ADF, Vasicek (3.2)


@dataclass(frozen=True)
class ADFTest:
    """Augmented Dickey-Fuller test of one ξ series (:func:`wavetime.stats.adf_test`).

    ``status`` is ``"ok"`` or why the series was not tested (then the numbers are NaN,
    ``used_lag`` -1 and ``mean_reverting`` False).
    """

    n_obs: int = col(doc="ξ samples tested")
    adf_stat: float = col(doc="statsmodels adfuller statistic")
    p_value: float = col(doc="statsmodels' MacKinnon p-value")
    used_lag: int = col(doc="lagged differences (autolag)")
    adf_stat_for_p_arch: float = col(
        doc="the statistic p_value_arch is computed at (statsmodels'; NaN without arch)"
    )
    p_value_arch: float = col(doc="arch mackinnonp(adf_stat, trend), as arch's ADF.pvalue")
    crit_5pct: float = col(doc="statsmodels' 5 % critical value")
    mean_reverting: bool = col(doc="p_value < alpha_level")
    status: str = col(doc="'ok' or why not tested")


@dataclass(frozen=True)
class VasicekFit:
    """Closed-form Vasicek MLE of one ξ series, eq. 14-16
    (:func:`wavetime.stats.vasicek_mle`)."""

    n_obs: int = col(doc="ξ samples used (M + 1)")
    alpha: float = col(doc="mean-reversion rate α [1/s]")
    mu: float = col(doc="long-run mean μ of ξ [s/s]")
    sigma: float = col(doc="volatility σ [1/sqrt(s)]")
    t_alpha: float = col(doc="t-statistic of α (observed information)")
    t_mu: float = col(doc="t-statistic of μ")
    t_sigma: float = col(doc="t-statistic of σ")
    se_alpha: float = col(doc="standard error of α")
    se_mu: float = col(doc="standard error of μ")
    se_sigma: float = col(doc="standard error of σ")
    eta1: float = col(doc="η₁ of eq. 15")
    eta2: float = col(doc="η₂ of eq. 16")
    loglik: float = col(doc="conditional log-likelihood at the estimate")
    valid: bool = col(doc="η₁ in (0, 1) and a positive definite information")
    status: str = col(doc="'ok' or why not valid")


# ------------------------------------------------------------------ the robust OU fit


@dataclass(frozen=True)
class IntegratedOUFit:
    """τ̃ as the integral of an OU ξ observed with error, the robust fit
    (:func:`wavetime.stats.integrated_ou_mle`)."""

    alpha: float = col("1/s", "mean-reversion rate α of eq. 7")
    mu: float = col(doc="long-run mean μ of ξ [s/s]")
    sigma: float = col("1/sqrt(s)", "volatility σ of eq. 7")
    alpha_low: float = col(doc="95 % log-scale Wald interval of α, low [1/s]")
    alpha_high: float = col(doc="95 % interval of α, high [1/s]")
    sigma_low: float = col(doc="95 % interval of σ, low [1/sqrt(s)]")
    sigma_high: float = col(doc="95 % interval of σ, high [1/sqrt(s)]")
    noise_s: float = col("s", "sign(s²)·sqrt|s²| of τ̃'s error variance s²")
    dt_s: float = col("s", "the model step Δ used")
    n_obs: int = col(doc="subsampled τ̃ values")
    loglik: float = col(doc="exact (Kalman) log-likelihood")
    valid: bool = col(doc="intervals available")
    status: str = col(doc="'ok', 'ok (intervals conditional on noise_s)' or why not valid")
    noise_var_s2: float = col(doc="error variance s² of τ̃ [s²], signed", table=False)
    smoothing_points: int = col(doc="points of the moving average in the model", table=False)
    smoothing_s: float = col(doc="support (m - 1)·dt of the moving average in the model [s]")
    smoothing_gain: float = col(doc="auto only: log-likelihood gain of the span", table=False)


@dataclass(frozen=True)
class MedianInterval:
    """Percentile bootstrap interval of a median (:func:`wavetime.stats.median_interval`)."""

    median: float = col(doc="the sample median")
    low: float = col(doc="the interval's low end")
    high: float = col(doc="the interval's high end")
    n: int = col(doc="finite values")
    n_boot: int = col(doc="bootstrap resamples")
    level: float = col(doc="coverage")


# ------------------------------------------------------------------ adequacy


@dataclass(frozen=True)
class LjungBoxTest:
    """Ljung-Box on the eq. 11 residuals of the eq. 14-16 fit
    (:func:`wavetime.stats.ljung_box_vasicek`)."""

    statistic: float = col(doc="Ljung-Box Q")
    p_value: float = col(doc="its p-value (model_df = 1)")
    lags: int = col(doc="lags tested")
    passes: bool = col(doc="p >= level: residuals white")
    status: str = col(doc="the Vasicek fit's status", table=False)


@dataclass(frozen=True)
class StationarityAgreement:
    """ADF, Phillips-Perron and KPSS on one ξ series
    (:func:`wavetime.stats.stationarity_agreement`)."""

    adf_p: float = col(doc="ADF p-value (statsmodels; H0 unit root)")
    pp_p: float = col(doc="Phillips-Perron p-value (arch; H0 unit root)")
    kpss_p: float = col(doc="KPSS p-value (statsmodels; H0 stationarity; in [0.01, 0.1])")
    adf_rejects: bool = col(doc="adf_p < level")
    pp_rejects: bool = col(doc="pp_p < level")
    kpss_rejects: bool = col(doc="kpss_p < level")
    verdict: str = col(doc="'stationary', 'unit root', 'conflict' or 'not tested'")
    status: str = col(doc="'ok' or why not tested", table=False)


# ------------------------------------------------------------------ the SSA model (section 7)


@dataclass(frozen=True)
class _SpeedAdaptation:
    """What both fits of the SSA speed-adaptation regression report (section 7)."""

    lambda_per_s: float = col("1/s", "sensitivity λ of the speed adaptation")
    lag_s: float = col("s", "reaction delay (the lag of best R²)")
    r2: float = col(doc="R² of the pooled regression at that lag")
    zeta_alpha_per_s: float = col("1/s", "OU rate of the residual ζ (eq. 14-16)")
    zeta_mu: float = col("m/s²", "OU mean of ζ")
    zeta_sigma: float = col(doc="OU volatility of ζ [m/s^2.5]")
    n_obs: int = col(doc="regression samples")
    lag_grid_s: np.ndarray = col("s", "the lags tried", table=False)
    r2_by_lag: np.ndarray = col(doc="R² at each lag", table=False)
    lambda_by_lag: np.ndarray = col(doc="λ at each lag", table=False)


@dataclass(frozen=True)
class SpeedAdaptationFit(_SpeedAdaptation):
    """The SSA regression of one pair (:func:`wavetime.ssa.fit_speed_adaptation`)."""

    zeta_valid: bool = col(doc="the OU fit of ζ is valid")
    zeta_status: str = col(doc="its status")


@dataclass(frozen=True)
class SpeedAdaptationPoolFit(_SpeedAdaptation):
    """One λ and lag for many pairs, ζ's OU parameters the medians over the pairs
    (:func:`wavetime.ssa.fit_speed_adaptation_pairs`)."""

    n_pairs: int = col(doc="pairs pooled")
    n_valid_zeta: int = col(doc="pairs whose OU fit of ζ is valid")
    per_pair: pd.DataFrame = col(doc="per pair: n_obs, r2 and ζ's OU fit", table=False)


# ------------------------------------------------------------------ the model's calibrations


@dataclass(frozen=True)
class _ModelCalibration:
    """What both calibrations of the stochastic Newell model (eq. 17-20) report."""

    params: StochasticNewellParams = col(doc="the calibrated parameters", table=False)
    vmax_mps: float = col("m/s", "free-flow speed")
    a_mps2: float = col("m/s²", "acceleration")
    tau_s: float = col("s", "Newell's τ")
    sigma_tilde_s: float = col("s", "σ̃ of the τ̃ random walk")
    s0_m: float = col("m", "jam spacing s0")
    tau_tilde_max_s: float = col("s", "upper bound of τ̃")
    w_mps: float = col("m/s", "wave speed implied", table=False)
    tau_tilde_min_s: float = col("s", "lower bound L/w of τ̃", table=False)
    n_evals: int = col(doc="objective evaluations")
    n_generations: int = col(doc="GA generations", table=False)
    n_polish_evals: int = col(doc="Nelder-Mead polish evaluations", table=False)
    history: np.ndarray = col(doc="best objective per generation", table=False)
    collapsed: bool = col(doc="the population collapsed", table=False)
    free_parameters: list[str] = col(doc="parameters not fixed by their bounds", table=False)
    n_runs: int = col(doc="stochastic runs per candidate", table=False)
    seed: int = col(doc="seed of the common random numbers")


@dataclass(frozen=True)
class PlatoonFit(_ModelCalibration):
    """One parameter set calibrated on platoon runs by eq. 27, section 6.1
    (:func:`wavetime.calibration.calibrate_platoon`)."""

    objective: float = col(doc="mean eq. 27 at the optimum, from full trajectories")
    objective_ga: float = col(doc="the GA's value (fused kernel)")
    rmpse_per_run: dict[str, float] = col(doc="eq. 27 per run", table=False)
    std_profile: pd.DataFrame = col(doc="Fig. 10 a1-c1 data", table=False)
    length_series: pd.DataFrame = col(doc="Fig. 10 a2-c2 data", table=False)
    simulated_example: pd.DataFrame = col(doc="stochastic run 0 (Fig. 10 a3-c3)", table=False)


@dataclass(frozen=True)
class TrajectoryFit(_ModelCalibration):
    """The model calibrated on one pair by the ARMPSE, eq. 28-29
    (:func:`wavetime.calibration.calibrate_trajectory`)."""

    armpse: float = col(doc="eq. 29 at the optimum")
    rmpse_runs: np.ndarray = col(doc="eq. 28 per stochastic run at the optimum", table=False)
    tau_tilde0: str = col(doc="initial τ̃ rule, 'spacing' or 'tau'", table=False)
    n_samples: int = col(doc="samples of the pair")


# ------------------------------------------------------------------ the output tables

#: adequacy.parquet's names of the :class:`LjungBoxTest` fields
# ------------------------------------------------------------------ the τ̃ model family


def _c(unit: str, doc: str, default: Any = math.nan, *, table: bool = True) -> Any:
    return col(unit, doc, table=table, default=default)


class _Replace:
    """``replace(**changes)``: a copy with changes (``dataclasses.replace``), typed loosely."""

    def replace(self, **changes: Any) -> Any:
        return dataclasses.replace(self, **changes)  # type: ignore[type-var]  # - self is a dataclass


@dataclass(frozen=True)
class TauModelFit(_Replace):
    """One member of the τ̃ model family fitted to one series (a row of ``tau_models.parquet``;
    :func:`wavetime.tau_models.compare_series`)."""

    run: str = _c("", "run label", "", table=False)
    follower: int = _c("", "follower vehicle id", -1, table=False)
    segment: int = _c("", "segment index", 0, table=False)
    model: str = _c("", "member: iou, ou, ouf; '+speed' with the follower's speed regressor", "")
    alpha: float = _c("1/s", "xi's mean-reversion rate (complex ouf roots: the damping rate)")
    alpha_low: float = _c("1/s", "95 % interval of alpha, lower end")
    alpha_high: float = _c("1/s", "95 % interval of alpha, upper end")
    kappa: float = _c("1/s", "tau~'s mean-reversion rate (0 for iou; complex: damping rate)")
    kappa_low: float = _c("1/s", "95 % interval of kappa, lower end")
    kappa_high: float = _c("1/s", "95 % interval of kappa, upper end")
    sigma: float = _c("1/sqrt(s)", "diffusion of xi (eq. 7's sigma); NaN for ou")
    sigma_low: float = _c("1/sqrt(s)", "95 % interval of sigma, lower end")
    sigma_high: float = _c("1/sqrt(s)", "95 % interval of sigma, upper end")
    sigma_tau: float = _c("sqrt(s)", "diffusion of tau~ itself (ou only)")
    sigma_tau_low: float = _c("sqrt(s)", "95 % interval of sigma_tau, lower end")
    sigma_tau_high: float = _c("sqrt(s)", "95 % interval of sigma_tau, upper end")
    mu: float = _c("", "mean of xi (iou only; ds/s)")
    a0: float = _c("1/s^2", "CAR(2) coefficient a0 = alpha*kappa (ouf)")
    a1: float = _c("1/s", "CAR(2) coefficient a1 = alpha + kappa (ouf)")
    period_s: float = _c("s", "period of tau~'s damped oscillation (complex ouf roots)")
    tau_sd_s: float = _c("s", "stationary standard deviation of tau~ (NaN for iou)")
    speed_coef: float = _c("s^2/m", "b of tau~ = m + b (v - mean v) + process (+speed models)")
    speed_coef_low: float = _c("s^2/m", "95 % interval of b (conditional on the rates), lower")
    speed_coef_high: float = _c("s^2/m", "95 % interval of b, upper end")
    speed_share: float = _c("", "share of the sample variance of tau~ explained by b (v - mean v)")
    noise_s: float = _c("s", "signed sd of tau~'s white error: sign(s2) sqrt|s2|")
    smoothing_s: float = _c("s", "support of the moving average in the model (0: none)", 0.0)
    step_s: float = _c("s", "step of the model (tau~ subsampled every step_s)")
    n_obs: int = _c("", "number of subsampled tau~ values", 0)
    loglik: float = _c("", "log-likelihood of the n_obs - 1 increments")
    n_params: int = _c("", "number of estimated parameters", 0)
    aicc: float = _c("", "AICc on the n_obs - 1 increments")
    bic: float = _c("", "BIC on the n_obs - 1 increments")
    selected: bool = _c("", "the member chosen for this series (exactly one per series)", False)
    valid: bool = _c("", "the data identify this fit (rates inside their resolvable range)", False)
    status: str = _c("", "'ok' or why not valid", "")


#: TauModelFit's columns a pooled fit reports too (units, docs from there)
_POOLED_SHARED = [
    "model",
    "alpha",
    "alpha_low",
    "alpha_high",
    "kappa",
    "kappa_low",
    "kappa_high",
    "sigma",
    "sigma_tau",
    "period_s",
    "tau_sd_s",
    "noise_s",
    "step_s",
    "n_obs",
    "loglik",
    "n_params",
    "aicc",
    "selected",
    "valid",
    "status",
]


def _pooled_type() -> type:
    shared = {f.name: f for f in dataclasses.fields(TauModelFit)}
    specs: list[tuple[str, Any, Any]] = [
        ("group", str, _c("", "data set or group name", "")),
        ("n_series", int, _c("", "series in the group", 0)),
    ]
    for name in _POOLED_SHARED:
        f = shared[name]
        specs.append((name, f.type, field(default=f.default, metadata=f.metadata)))
    specs += [
        (
            "lr",
            float,
            _c("", "kappa = 0 test: 2(loglik of ouf with iou's drifts - loglik_iou); NaN: none"),
        ),
        ("lr_p", float, _c("", "parametric-bootstrap p-value of lr under pooled iou (NaN: none)")),
        ("lr_boot", int, _c("", "bootstrap replicates used (0: no bootstrap)", 0)),
        ("rule", str, _c("", "how 'selected' was decided (bootstrap test or AICc, and why)", "")),
    ]
    doc = "One member fitted to a group of series sharing rates, σ and the error (summed loglik)."
    return dataclasses.make_dataclass(
        "TauPooledFit", specs, bases=(_Replace,), frozen=True, namespace={"__doc__": doc}
    )


#: A pooled fit (:func:`wavetime.tau_models.pooled.pooled_fit`): ``group, n_series`` and the
#: columns :data:`_POOLED_SHARED` of :class:`TauModelFit` (``n_obs``: all samples; ``n_params``:
#: shared parameters + one drift per series for ``iou``), then the group's κ = 0 test
#: (``lr, lr_p, lr_boot``: :mod:`wavetime.tau_models.pooled_boot`) and the ``rule`` applied.
TauPooledFit: Any = _pooled_type()


LJUNG_BOX_RENAME = {
    "statistic": "ljung_box_stat",
    "p_value": "ljung_box_p",
    "lags": "ljung_box_lags",
    "passes": "ljung_box_passes",
}
_RUN = Column("run", doc="run identifier")
_FOLLOWER = Column("follower", doc="follower vehicle (leader: follower - 1)")
_SEGMENT = Column("segment", doc="oscillation segment of the pair")
SERIES_KEY = (_RUN, _FOLLOWER, _SEGMENT)

NEWELL_TABLE = Table.of(
    "newell.parquet",
    _RUN,
    _FOLLOWER,
    from_fields(NewellFit),
    Column("n_samples", doc="samples of the pair"),
    from_fields(WaveSpeedIdentification),
    Column("w_pair_mps", doc="the pair's own w [m/s] (w_mps is the pooled one if w_pooled)"),
    Column("w_pooled", doc="w_mps is the run's pooled w (newell.pool_w)"),
)
ADF_TABLE = Table.of(
    "adf.parquet",
    SERIES_KEY,
    from_fields(ADFTest),
    Column("n_undefined", doc="samples where τ̃ is undefined"),
)
VASICEK_TABLE = Table.of("vasicek.parquet", SERIES_KEY, from_fields(VasicekFit))
ROBUST_TABLE = Table.of(
    "ou_robust.parquet",
    SERIES_KEY,
    from_fields(IntegratedOUFit, drop=("smoothing_s",)),
    from_fields(NewellFit, "w_mps"),
    Column("w_low_mps", doc="newell.parquet's 95 % w interval, low [m/s]"),
    Column("w_high_mps", doc="and high [m/s]"),
    Column("alpha_at_w_low", doc="α with τ̃ re-extracted at w_low_mps [1/s]"),
    Column("alpha_at_w_high", doc="α at w_high_mps [1/s]"),
    Column("sigma_at_w_low", doc="σ at w_low_mps [1/sqrt(s)]"),
    Column("sigma_at_w_high", doc="σ at w_high_mps [1/sqrt(s)]"),
    from_fields(IntegratedOUFit, "smoothing_s"),
)
ADEQUACY_TABLE = Table.of(
    "adequacy.parquet",
    SERIES_KEY,
    from_fields(LjungBoxTest, rename=LJUNG_BOX_RENAME),
    from_fields(StationarityAgreement),
)
#: ``stochastic_calibration/{run}.parquet``: eq. 28-29 per pair
TRAJECTORY_TABLE = Table.of(
    "stochastic_calibration/{run}.parquet",
    _RUN,
    _FOLLOWER,
    from_fields(TrajectoryFit, drop=("n_evals", "seed", "n_samples")),
    from_fields(TrajectoryFit, "n_samples", "n_evals", "seed"),
)
#: the canonical trajectory table every reader returns (``wavetime.io.CANONICAL_COLUMNS``)
CANONICAL_TABLE = Table.of(
    "canonical/{run}.parquet",
    _RUN,
    Column("vehicle", doc="platoon order, 1 = leader"),
    Column("time_s", "s", "time since the run's first sample, on a constant grid"),
    Column("position_m", "m", "position along the road"),
    Column("speed_mps", "m/s", "speed"),
)
#: a run's wave travel time table (eq. 4-5), in ``batches/wave_travel_time/{k}.parquet``
WTT_TABLE = Table.of(
    "wave_travel_time",
    Column("time_s", "s", "the follower's sample time"),
    _FOLLOWER,
    _SEGMENT,
    Column("tau_tilde_s", "s", "wave travel time τ̃ (NaN where undefined)"),
    Column("xi", "s/s", "its rate ξ = dτ̃/dt (NaN at the first defined sample)"),
)
#: ``tau_models.parquet``: one row per (run, follower, segment, model) (issue 17)
TAU_MODELS_TABLE = Table.of("tau_models.parquet", SERIES_KEY, from_fields(TauModelFit))
#: every output table laid out here, by name
TABLES = {
    t.name: t
    for t in (
        CANONICAL_TABLE,
        WTT_TABLE,
        NEWELL_TABLE,
        ADF_TABLE,
        VASICEK_TABLE,
        ROBUST_TABLE,
        ADEQUACY_TABLE,
        TRAJECTORY_TABLE,
        TAU_MODELS_TABLE,
    )
}

"""Result types of the τ̃ model comparison; the table columns and their units come from here.

One frozen dataclass per row kind; :func:`columns` and :func:`units` derive the column list
and the units (recorded in the Parquet metadata under ``units``) from the fields, so the
tables, the readers and the docs share one definition.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any

import pandas as pd

__all__ = ["MemberFit", "PooledFit", "columns", "units", "to_frame"]

_NAN = math.nan


def _f(unit: str, doc: str, default: Any = _NAN) -> Any:
    return field(default=default, metadata={"unit": unit, "doc": doc})


class _Replace:
    """``replace(**changes)``: a copy with changes (``dataclasses.replace``), typed loosely."""

    def replace(self, **changes: Any) -> Any:
        return dataclasses.replace(self, **changes)  # type: ignore[type-var]  # - self is a dataclass


@dataclass(frozen=True)
class MemberFit(_Replace):
    """One member fitted to one τ̃ series (one row of ``tau_models.parquet``)."""

    run: str = _f("", "run label", "")
    follower: int = _f("", "follower vehicle id", -1)
    segment: int = _f("", "segment index", 0)
    model: str = _f("", "member: iou, ou, ouf; '+speed' with the follower's speed regressor", "")
    alpha: float = _f("1/s", "xi's mean-reversion rate (complex ouf roots: the damping rate)")
    alpha_low: float = _f("1/s", "95 % interval of alpha, lower end")
    alpha_high: float = _f("1/s", "95 % interval of alpha, upper end")
    kappa: float = _f("1/s", "tau~'s mean-reversion rate (0 for iou; complex: damping rate)")
    kappa_low: float = _f("1/s", "95 % interval of kappa, lower end")
    kappa_high: float = _f("1/s", "95 % interval of kappa, upper end")
    sigma: float = _f("1/sqrt(s)", "diffusion of xi (eq. 7's sigma); NaN for ou")
    sigma_low: float = _f("1/sqrt(s)", "95 % interval of sigma, lower end")
    sigma_high: float = _f("1/sqrt(s)", "95 % interval of sigma, upper end")
    sigma_tau: float = _f("sqrt(s)", "diffusion of tau~ itself (ou only)")
    sigma_tau_low: float = _f("sqrt(s)", "95 % interval of sigma_tau, lower end")
    sigma_tau_high: float = _f("sqrt(s)", "95 % interval of sigma_tau, upper end")
    mu: float = _f("", "mean of xi (iou only; ds/s)")
    a0: float = _f("1/s^2", "CAR(2) coefficient a0 = alpha*kappa (ouf)")
    a1: float = _f("1/s", "CAR(2) coefficient a1 = alpha + kappa (ouf)")
    period_s: float = _f("s", "period of tau~'s damped oscillation (complex ouf roots)")
    tau_sd_s: float = _f("s", "stationary standard deviation of tau~ (NaN for iou)")
    speed_coef: float = _f("s^2/m", "b of tau~ = m + b (v - mean v) + process (+speed models)")
    speed_coef_low: float = _f("s^2/m", "95 % interval of b (conditional on the rates), lower")
    speed_coef_high: float = _f("s^2/m", "95 % interval of b, upper end")
    speed_share: float = _f("", "share of the sample variance of tau~ explained by b (v - mean v)")
    noise_s: float = _f("s", "signed sd of tau~'s white error: sign(s2) sqrt|s2|")
    smoothing_s: float = _f("s", "support of the moving average in the model (0: none)", 0.0)
    step_s: float = _f("s", "step of the model (tau~ subsampled every step_s)")
    n_obs: int = _f("", "number of subsampled tau~ values", 0)
    loglik: float = _f("", "log-likelihood of the n_obs - 1 increments")
    n_params: int = _f("", "number of estimated parameters", 0)
    aicc: float = _f("", "AICc on the n_obs - 1 increments")
    bic: float = _f("", "BIC on the n_obs - 1 increments")
    selected: bool = _f("", "the member chosen for this series (exactly one per series)", False)
    valid: bool = _f("", "the data identify this fit (rates inside their resolvable range)", False)
    status: str = _f("", "'ok' or why not valid", "")


#: MemberFit's columns a pooled fit reports too (their units and docs come from MemberFit)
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
    shared = {f.name: f for f in dataclasses.fields(MemberFit)}
    specs: list[tuple[str, Any, Any]] = [
        ("group", str, _f("", "data set or group name", "")),
        ("n_series", int, _f("", "series in the group", 0)),
    ]
    for name in _POOLED_SHARED:
        f = shared[name]
        specs.append((name, f.type, field(default=f.default, metadata=f.metadata)))
    doc = "One member fitted to a group of series sharing rates, σ and the error (summed loglik)."
    return dataclasses.make_dataclass(
        "PooledFit", specs, bases=(_Replace,), frozen=True, namespace={"__doc__": doc}
    )


#: A pooled fit (:func:`wavetime.tau_models.pooled.pooled_fit`): ``group, n_series`` and the
#: columns :data:`_POOLED_SHARED` of :class:`MemberFit` (``n_obs``: all samples; ``n_params``:
#: shared parameters + one drift per series for ``iou``).
PooledFit: Any = _pooled_type()


def columns(cls: type) -> list[str]:
    """The table columns of a result type, in field order."""
    return [f.name for f in dataclasses.fields(cls)]


def units(cls: type) -> dict[str, str]:
    """``{column: unit}`` of a result type (empty unit: dimensionless or a label)."""
    return {f.name: str(f.metadata.get("unit", "")) for f in dataclasses.fields(cls)}


def to_frame(rows: list[Any], cls: type) -> pd.DataFrame:
    """A table of result objects (typed empty table when there are none)."""
    cols = columns(cls)
    if not rows:
        return pd.DataFrame({c: pd.Series([], dtype=object) for c in cols})
    return pd.DataFrame([dataclasses.astuple(r) for r in rows], columns=cols)

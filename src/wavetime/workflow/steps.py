"""The settings of each step: exactly what its outputs depend on (a rule's ``params``).

Each step of the analysis takes one frozen dataclass, built from :class:`Settings` by the
function named after the step; the rule passes :func:`~wavetime.workflow.settings.to_params`
of it as its ``params`` (so a change of any other setting leaves the step's outputs alone)
and its script rebuilds it with :func:`~wavetime.workflow.settings.from_params`. The dict
is also the outputs' ``config_hash``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from .settings import GA, Adf, Settings, to_params

__all__ = [
    "AdfVasicekStep",
    "NewellStep",
    "WaveTravelTimeStep",
    "adf_vasicek_step",
    "newell_step",
    "wave_travel_time_step",
]


@dataclass(frozen=True)
class NewellStep:
    """Step 2, Newell's (τ, w) by GA per pair (eq. 1-3, 6) and how well eq. 6 identifies w.

    ``seed`` is the config's (each pair's GA seed derives from it, the data set, the run and
    the follower)."""

    tau_bounds_s: tuple[float, float]
    w_bounds_mps: tuple[float, float]
    vmax_mps: float | None
    n_starts: int
    ga: GA
    seed: int
    pool_w: bool = False
    w_profile_points: int = 41

    def calibration(self) -> dict[str, Any]:
        """The GA part alone (what the SSA comparison's Newell fit also uses)."""
        out = to_params(self)
        del out["pool_w"], out["w_profile_points"]
        return out


def newell_step(s: Settings) -> NewellStep:
    n = s.newell
    return NewellStep(
        tau_bounds_s=n.tau_bounds_s,
        w_bounds_mps=n.w_bounds_mps,
        vmax_mps=n.vmax_mps,
        n_starts=n.n_starts,
        ga=n.ga,
        seed=s.seed,
        pool_w=n.pool_w,
        w_profile_points=n.w_profile_points,
    )


@dataclass(frozen=True)
class WaveTravelTimeStep:
    """Step 3, τ̃ and ξ per pair (eq. 4-5), cut into oscillation intervals (section 4) if
    the data set's ``segments`` is ``oscillation`` (``segment_params``: the ``segments``
    section then, else empty)."""

    dt_s: float
    segments: str = "none"
    segment_params: dict[str, float] = field(default_factory=dict)


def wave_travel_time_step(s: Settings, dataset: str) -> WaveTravelTimeStep:
    seg = s.segment_params(dataset)
    return WaveTravelTimeStep(
        dt_s=s.dt_s,
        segments=s.datasets[dataset].segments,
        segment_params=to_params(seg) if seg is not None else {},
    )


@dataclass(frozen=True)
class AdfVasicekStep:
    """Steps 4-5, the ADF test (eq. 7-10) and the Vasicek MLE (eq. 11-16) of each ξ series."""

    dt_s: float
    adf: Adf


def adf_vasicek_step(s: Settings) -> AdfVasicekStep:
    return AdfVasicekStep(dt_s=s.dt_s, adf=s.adf)

"""Settings of the prediction step (config section ``prediction``), one frozen dataclass."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from ..errors import input_error

#: The models of issue 19, in table order (``tau_model``: the selected member of issue 17;
#: ``laval_published``: Laval et al.'s own beta, sigma~ beside the ones estimated here).
MODEL_NAMES = ("paper", "paper_fitted", "tau_model", "laval", "laval_published", "newell")


@dataclass(frozen=True)
class PredictionSettings:
    """Everything the prediction outputs depend on.

    Attributes
    ----------
    n_runs
        Simulated replications ``R`` per platoon and model (issue 19: 200).
    models
        Which of :data:`MODEL_NAMES` to run.
    score_step_s
        CRPS and coverage are time means over samples this far apart (0: every sample).
    n_boot
        Bootstrap replications of the bands and of the table medians.
    block_s
        Block length (s) of the moving-block bootstrap of sigma_v within one run.
    l_veh_m
        Vehicle length of the model (Table 3: 5 m).
    laval_margin_m
        A recorded step is on the free branch (Laval estimation) when it stays this far short
        of the congested bound.
    laval_free_headway_s
        ... and its time headway (spacing / speed) exceeds this: a driver in free flow, which
        Laval's free branch describes (car-following steps would fit the following, not the
        desired acceleration).
    laval_min_steps
        Fewer free steps keep Laval et al.'s published values.
    seed
        The config seed (every draw derives from it).
    dt_s
        Grid step of the data.
    """

    n_runs: int = 200
    models: tuple[str, ...] = MODEL_NAMES
    score_step_s: float = 0.5
    n_boot: int = 1000
    block_s: float = 10.0
    l_veh_m: float = 5.0
    laval_margin_m: float = 1.0
    laval_free_headway_s: float = 4.0
    laval_min_steps: int = 30
    seed: int = 0
    dt_s: float = 0.1

    def __post_init__(self) -> None:
        where = "config 'prediction'"
        bad = [m for m in self.models if m not in MODEL_NAMES]
        if bad or not self.models:
            raise input_error(
                where, "key 'models'", repr(list(self.models)), f"names of {MODEL_NAMES}"
            )
        for name in ("n_runs", "n_boot", "laval_min_steps"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < 1:
                raise input_error(where, f"key '{name}'", repr(v), "an integer >= 1")
        if not (isinstance(self.score_step_s, (int, float)) and self.score_step_s >= 0):
            raise input_error(where, "key 'score_step_s'", repr(self.score_step_s), "a number >= 0")
        for name in ("block_s", "l_veh_m", "laval_margin_m", "laval_free_headway_s", "dt_s"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and v > 0):
                raise input_error(where, f"key '{name}'", repr(v), "a number > 0")

    @classmethod
    def from_config(
        cls, section: Mapping[str, Any], *, seed: int, dt_s: float, l_veh_m: float
    ) -> PredictionSettings:
        """Build from the config section (unknown keys are an error)."""
        known = {f.name for f in dataclasses.fields(cls)} - {"seed", "dt_s", "l_veh_m"}
        extra = sorted(set(section) - known)
        if extra:
            raise input_error(
                "config 'prediction'",
                f"key '{extra[0]}'",
                "an unknown key",
                f"one of {sorted(known)}",
            )
        kw = dict(section)
        if "models" in kw:
            kw["models"] = tuple(kw["models"])
        return cls(**kw, seed=int(seed), dt_s=float(dt_s), l_veh_m=float(l_veh_m))

    def as_params(self) -> dict[str, Any]:
        """The settings as plain values (a rule's params)."""
        d = dataclasses.asdict(self)
        d["models"] = list(self.models)
        return d

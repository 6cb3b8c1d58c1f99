"""Settings of the prediction step (config section ``prediction``), one frozen dataclass."""

from __future__ import annotations

from dataclasses import dataclass

from ..errors import input_error
from ..workflow.settings import PREDICTION_MODELS, PredictionOptions

#: The models of issue 19, in table order (:data:`wavetime.workflow.settings.PREDICTION_MODELS`).
MODEL_NAMES = PREDICTION_MODELS


@dataclass(frozen=True)
class PredictionSettings(PredictionOptions):
    """Everything the prediction outputs depend on: the ``prediction`` keys
    (:class:`~wavetime.workflow.settings.PredictionOptions`, their defaults written there) with
    the config's vehicle length, seed and grid step.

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
    laval_margin_m
        A recorded step is on the free branch (Laval estimation) when it stays this far short
        of the congested bound.
    laval_free_headway_s
        ... and its time headway (spacing / speed) exceeds this: a driver in free flow, which
        Laval's free branch describes (car-following steps would fit the following, not the
        desired acceleration).
    laval_min_steps
        Fewer free steps keep Laval et al.'s published values.
    l_veh_m
        Vehicle length of the model (Table 3: 5 m).
    seed
        The config seed (every draw derives from it).
    dt_s
        Grid step of the data.
    """

    l_veh_m: float = 5.0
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

"""The per-data-set table of issue 19: models x scores, medians with bootstrap intervals."""

from __future__ import annotations

import numpy as np
import pandas as pd

from ._results import ModelSummary

#: Scores of the table and whether lower is better (coverage: closest to nominal is best).
SCORES: dict[str, str | float] = {
    "crps_position_m": "low",
    "crps_speed_mps": "low",
    "cover50": 0.5,
    "cover90": 0.9,
    "sd_error_mps": "abs",
}


def summarise_scores(
    scores: pd.DataFrame, *, n_boot: int, rng: np.random.Generator
) -> list[ModelSummary]:
    """Median of each score per model, 95 % bootstrap interval (followers resampled).

    Ranks: CRPS lowest first; coverage nearest its nominal level; sd error smallest |median|.
    """
    out: list[ModelSummary] = []
    models = list(dict.fromkeys(scores["model"].astype(str)))
    for score, rule in SCORES.items():
        meds = {}
        rows = []
        for m in models:
            v = scores.loc[scores["model"] == m, score].to_numpy(dtype=float)
            v = v[np.isfinite(v)]
            med = float(np.median(v)) if v.size else float("nan")
            if v.size:
                boot = np.median(v[rng.integers(0, v.size, size=(n_boot, v.size))], axis=1)
                lo, hi = (float(x) for x in np.quantile(boot, [0.025, 0.975]))
            else:
                lo = hi = float("nan")
            meds[m] = med
            rows.append((m, med, lo, hi, int(v.size)))
        if rule == "low":
            key = {m: meds[m] for m in models}
        elif rule == "abs":
            key = {m: abs(meds[m]) for m in models}
        else:
            nominal = float(rule)
            key = {m: abs(meds[m] - nominal) for m in models}
        order = sorted(models, key=lambda m: np.inf if np.isnan(key[m]) else key[m])
        rank = {m: i + 1 for i, m in enumerate(order)}
        out += [ModelSummary(m, score, med, lo, hi, n, rank[m]) for m, med, lo, hi, n in rows]
    return out

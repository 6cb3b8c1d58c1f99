"""The paper's printed parameter values, defined once (no numba: the workflow can import it).

* :data:`PAPER_TABLE3` — Table 3 (sec. 6.1, the GA calibration of eq. 27 on the 25-car
  platoon): v_max 80 km/h, a 0.5 m/s², τ 1.1 s, σ̃ 0.055 s, s₀ 2 m, τ̃_max 2.5 s.
* :data:`PAPER_FIG11` — the Fig. 11 caption (sec. 6.2): as Table 3 but a = 1.0 m/s².

``data/paper/paper_numbers.csv`` is the scorecard's transcription of every reported number with
its place in the paper; ``tests/test_model.py`` checks these constants against it, and the
shipped ``config/*.yaml`` (``model.paper_table3``, ``bottleneck.params``, which a user may
change) against these constants.
"""

from __future__ import annotations

__all__ = ["KMH", "PAPER_TABLE3", "PAPER_FIG11"]

#: 1 km/h in m/s.
KMH = 1.0 / 3.6

PAPER_TABLE3: dict[str, float] = {
    "vmax_mps": 80.0 * KMH,
    "a_mps2": 0.5,
    "tau_s": 1.1,
    "sigma_tilde_s": 0.055,
    "s0_m": 2.0,
    "tau_tilde_max_s": 2.5,
}
PAPER_FIG11: dict[str, float] = {**PAPER_TABLE3, "a_mps2": 1.0}

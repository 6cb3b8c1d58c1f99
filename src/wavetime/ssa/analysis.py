"""Wave travel time and its rate for a simulated SSA pair, with their statistics (Fig. 14)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from ..checks import as_finite_1d
from ..errors import input_error
from ..stats import adf_test, vasicek_mle
from ..wave import wave_travel_time, wave_travel_time_rate
from ._shared import _MIN_OBS, _positive


# --------------------------------------------------------------------------------------------
# wave travel time of the simulated pair (Fig. 14)
# --------------------------------------------------------------------------------------------
def _longest_finite_run(x: np.ndarray) -> tuple[int, int]:
    """[start, stop) of the longest run of consecutive finite values (first one on ties)."""
    finite = np.isfinite(x)
    if not finite.any():
        return 0, 0
    edges = np.diff(np.concatenate([[0], finite.astype(np.int8), [0]]))
    starts, stops = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
    i = int(np.argmax(stops - starts))
    return int(starts[i]), int(stops[i])


def ssa_wave_travel_time_analysis(
    sim: Mapping[str, Any],
    leader_position_m: Any,
    time_s: Any,
    w_mps: float | None,
    dt_s: float = 0.1,
    adf_kwargs: Mapping[str, Any] | None = None,
    *,
    newell_kwargs: Mapping[str, Any] | None = None,
) -> dict[str, Any]:
    """Wave travel time, its rate and their statistics for a simulated SSA pair (Fig. 14).

    Runs the analysis steps' own functions on the simulated pair: :math:`\\tilde\\tau_n(t)` by
    :func:`wavetime.wave.wave_travel_time` (eq. 4–5, Fig. 1), :math:`\\xi_n` by
    :func:`wavetime.wave.wave_travel_time_rate`, the ADF test by
    :func:`wavetime.stats.adf_test` and the Vasicek MLE (eq. 13–16) by
    :func:`wavetime.stats.vasicek_mle`. The statistics are computed on the longest run of
    consecutive finite :math:`\\xi` values (``xi`` is NaN where :math:`\\tilde\\tau` is
    undefined, e.g. at the start of the record).

    Parameters
    ----------
    sim
        Output of :func:`simulate_ssa_pair` (uses ``position_m``).
    leader_position_m
        The leader's positions on the same grid.
    time_s
        The common time grid.
    w_mps
        Newell's wave speed for :math:`\\tilde\\tau`. If None, it is calibrated on the
        simulated pair with :func:`wavetime.newell.calibrate_newell` called with
        ``newell_kwargs`` (its keyword arguments: ``tau_bounds_s``, ``w_bounds_mps``,
        ``vmax_mps``, ``ga``, ``seed``, ``n_starts``).
    dt_s
        Sampling step for :math:`\\xi` and the Vasicek MLE.
    adf_kwargs
        Keyword arguments of :func:`wavetime.stats.adf_test` (``regression``, ``maxlag``,
        ``autolag``, ``alpha_level``).
    newell_kwargs
        Keyword arguments of :func:`wavetime.newell.calibrate_newell` (only if ``w_mps`` is None).

    Returns
    -------
    dict
        ``w_mps``, ``newell`` (the :class:`~wavetime.newell.NewellFit`, or None),
        ``tau_tilde_s`` and ``xi`` (shape ``(T,)``), ``xi_start``/``xi_stop`` (the analysed
        slice), ``n_obs``, ``adf`` and ``vasicek`` (:class:`~wavetime.stats.ADFTest`,
        :class:`~wavetime.stats.VasicekFit`), and the summary ``adf_stat``, ``p_value``,
        ``mean_reverting``, ``alpha_per_s``, ``mu``, ``sigma``, ``vasicek_valid``.
    """
    src = "ssa_wave_travel_time_analysis"
    t = as_finite_1d(time_s, "time_s", src)
    xl = as_finite_1d(leader_position_m, "leader_position_m", src)
    if "position_m" not in sim:
        raise input_error(
            src,
            "argument 'sim'",
            f"keys {sorted(sim)}",
            "the output of simulate_ssa_pair (with 'position_m')",
        )
    xf = as_finite_1d(sim["position_m"], "sim['position_m']", src)
    if not (t.size == xl.size == xf.size):
        raise input_error(
            src,
            "arguments 'time_s', 'leader_position_m', sim['position_m']",
            f"lengths {t.size}, {xl.size}, {xf.size}",
            "equal lengths",
        )
    dt = _positive(dt_s, "dt_s", src)
    newell = None
    if w_mps is None:
        # lazy: the Newell GA (~0.5 s) only for the SSA's tau~ analysis
        from ..newell import calibrate_newell

        newell = calibrate_newell(t, xl, xf, **dict(newell_kwargs or {}))
        w = newell.w_mps
    else:
        w = _positive(w_mps, "w_mps", src)
    tau_tilde = np.asarray(wave_travel_time(t, xl, xf, w), dtype=float)
    xi = np.asarray(wave_travel_time_rate(tau_tilde, dt), dtype=float)
    start, stop = _longest_finite_run(xi)
    seg = xi[start:stop]
    if seg.size < _MIN_OBS:
        raise input_error(
            src,
            "the simulated pair",
            f"{seg.size} consecutive finite xi values",
            f"at least {_MIN_OBS} (is w_mps = {w} sensible for this pair?)",
        )
    adf = adf_test(seg, **dict(adf_kwargs or {}))
    ou = vasicek_mle(seg, dt)
    return {
        "w_mps": w,
        "newell": newell,
        "tau_tilde_s": tau_tilde,
        "xi": xi,
        "xi_start": start,
        "xi_stop": stop,
        "n_obs": int(seg.size),
        "adf": adf,
        "vasicek": ou,
        "adf_stat": float(adf.adf_stat),
        "p_value": float(adf.p_value),
        "mean_reverting": bool(adf.mean_reverting),
        "alpha_per_s": float(ou.alpha),
        "mu": float(ou.mu),
        "sigma": float(ou.sigma),
        "vasicek_valid": bool(ou.valid),
    }

"""Figures of the stochastic model (sections 5-7): Figs. 9-14 (simulations, calibration to
trajectories, SSA)."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import pandas as pd
from matplotlib.cm import ScalarMappable
from matplotlib.colors import Normalize
from matplotlib.figure import Figure
from matplotlib.transforms import Bbox

from ..errors import input_error
from ._shared import (
    _GREY_BAND,
    _SPEED_CMAP,
    _TRAJ_COLS,
    FS_LABEL,
    FS_TICK,
    FS_TITLE,
    OKABE_ITO,
    SPEED_LABEL,
    TAU_TILDE,
    TIME_LABEL,
    XI,
    _array,
    _artefact_title,
    _draw_spatiotemporal,
    _finish,
    _format_cell,
    _legend,
    _new_figure,
    _note_figure,
    _panel_list,
    _require_frame,
    _require_keys,
    _same_length,
    _speed_norm,
    _style,
    _wrap_panel_title,
)


def fig14_ssa(
    time_s: Any,
    v_leader: Any,
    v_follower: Any,
    spacing_m: Any,
    tau_tilde_s: Any,
    xi: Any,
    alpha: float,
    sigma: float,
    title: str,
) -> Figure:
    """Fig. 14 — an SSA-model pair: (a) speeds and spacing, (b) τ̃, (c) ξ with α and σ.

    Parameters
    ----------
    time_s, v_leader, v_follower, spacing_m, tau_tilde_s, xi
        Equal-length arrays: time (s), leader and follower speeds (m/s), the follower's spacing
        (m), its wave travel time :math:`\\tilde\\tau_n(t)` (s) and
        :math:`\\xi_n(t)` (s/s); NaN allowed (gaps).
    alpha, sigma
        Vasicek estimates of Eq. (14) for this :math:`\\xi_n` series, quoted in panel (c)'s
        title as α in 1/s and σ in s^-1/2 (ξ is dimensionless, so Eq. (7) gives σ the unit
        s^-1/2; the paper prints "σ = 0.022 s").
    title
        Figure title; prefixed with "Fig. 14 — " if it does not start so.

    Returns
    -------
    matplotlib.figure.Figure
    """
    who = "fig14_ssa input"
    title = _artefact_title("Fig. 14", title, who)
    t = _array(time_s, "time_s", who)
    vl = _array(v_leader, "v_leader", who)
    vf = _array(v_follower, "v_follower", who)
    sp = _array(spacing_m, "spacing_m", who)
    tau = _array(tau_tilde_s, "tau_tilde_s", who)
    x = _array(xi, "xi", who)
    _same_length(who, time_s=t, v_leader=vl, v_follower=vf, spacing_m=sp, tau_tilde_s=tau, xi=x)
    fig = _new_figure(9.0, 7.5)
    ax_a, ax_b, ax_c = fig.subplots(3, 1, sharex=True)
    h1 = ax_a.plot(t, vl, color=OKABE_ITO["orange"], ls="--", lw=1.1, label=r"$v_{n-1}$ leader")[0]
    h2 = ax_a.plot(t, vf, color=OKABE_ITO["blue"], lw=1.1, label=r"$v_n$ follower")[0]
    ax_s = ax_a.twinx()
    h3 = ax_s.plot(t, sp, color=OKABE_ITO["green"], ls=":", lw=1.5, label="spacing $d_n$")[0]
    _style(ax_a, None, SPEED_LABEL, "(a) speeds of leader and follower, spacing of the follower")
    ax_s.set_ylabel("spacing (m)", fontsize=FS_LABEL)
    ax_s.tick_params(labelsize=FS_TICK)
    _legend(ax_s, [h1, h2, h3], loc="best")  # on the twin: it is drawn last, so on top
    ax_b.plot(t, tau, color=OKABE_ITO["black"], lw=1.1)
    _style(ax_b, None, TAU_TILDE + " (s)", r"(b) $\tilde{\tau}_n(t)$ of the follower")
    ax_c.axhline(0.0, color=OKABE_ITO["vermillion"], lw=0.8, ls="--")
    ax_c.plot(t, x, color=OKABE_ITO["blue"], lw=0.8)
    _style(
        ax_c,
        TIME_LABEL,
        XI + " (s/s)",
        rf"(c) $\xi_n(t)$ of the follower: $\alpha$ = {float(alpha):.3g} s$^{{-1}}$, "
        rf"$\sigma$ = {float(sigma):.3g} s$^{{-1/2}}$",
    )
    return _finish(fig, title)


# --------------------------------------------------------------------------------------------
# simulations (Figs. 9-13)
# --------------------------------------------------------------------------------------------


def fig09_sqrt_n(n: Any, sim_std_mps: Any, theory_std_mps: Any, title: str) -> Figure:
    """Fig. 9 — speed standard deviation along the platoon: simulation vs Eq. (26), √n σ_ε.

    Parameters
    ----------
    n
        Car numbers (0 = the leading car at constant speed).
    sim_std_mps
        Simulated speed standard deviation of each car (m/s), drawn as markers.
    theory_std_mps
        Analytical standard deviation of Eq. (26) (m/s), drawn as a line and computed by the
        caller. (Eq. (24) carries the factor w/τ that Eq. (25) drops: in m/s it reads
        :math:`\\sqrt{n}\\,(w/\\tau)\\,\\sigma^\\varepsilon_n`; the legend therefore says only
        "analytical, Eq. (26)".)
    title
        Figure title; prefixed with "Fig. 9 — " if it does not start so.

    Returns
    -------
    matplotlib.figure.Figure
    """
    who = "fig09_sqrt_n input"
    title = _artefact_title("Fig. 9", title, who)
    nn = _array(n, "n", who)
    sim = _array(sim_std_mps, "sim_std_mps", who)
    th = _array(theory_std_mps, "theory_std_mps", who)
    _same_length(who, n=nn, sim_std_mps=sim, theory_std_mps=th)
    order = np.argsort(nn, kind="stable")
    fig = _new_figure(6.5, 4.5)
    ax = fig.subplots()
    ax.plot(nn[order], th[order], color=OKABE_ITO["black"], lw=1.4, label="analytical, Eq. (26)")
    ax.plot(
        nn[order],
        sim[order],
        ls="none",
        marker="o",
        ms=5,
        mfc="none",
        mew=1.3,
        color=OKABE_ITO["vermillion"],
        label="simulation",
    )
    _style(ax, "car number n (–)", "speed standard deviation (m/s)", None)
    _legend(ax, loc="upper left")
    return _finish(fig, title)


def fig10_platoon(
    panels: Sequence[Mapping[str, Any]],
    title: str,
    *,
    speed_range_mps: tuple[float, float] | None = None,
    note: str | None = None,
) -> Figure:
    """Fig. 10 — platoon simulations vs the 25-car experiment, one column per leader speed.

    Row 1 (a1-c1): speed standard deviation along the platoon, simulated vs empirical (the
    :math:`\\sigma_{v_n}` of Eq. (27)); row 2 (a2-c2): platoon length :math:`l_p` over time,
    simulated vs empirical; row 3 (a3-c3): the simulated spatiotemporal diagram (colour =
    speed, one shared colour bar).

    Parameters
    ----------
    panels
        1-4 dicts with keys ``label`` (e.g. ``"v_leading = 50 km/h (run p101)"``), ``vehicle``,
        ``std_sim_mps``, ``std_emp_mps`` (equal length; 1 = leading car), ``time_s``,
        ``length_sim_m``, ``length_emp_m`` and ``traj`` (canonical table of the simulated
        platoon). If the empirical length is on its own time grid, give it as
        ``time_emp_s`` (then ``length_emp_m`` matches ``time_emp_s``).
    title
        Figure title; prefixed with "Fig. 10 — " if it does not start so.
    speed_range_mps
        Colour-scale limits of row 3; default 0 … ceil(max simulated speed).
    note
        With no panels: the one-line reason, drawn in place of the panels (a set with no
        run usable for eq. 27).

    Returns
    -------
    matplotlib.figure.Figure
    """
    who = "fig10_platoon input"
    title = _artefact_title("Fig. 10", title, who)
    panels = _panel_list(panels, who, min_n=0 if note else 1, max_n=4)
    if not panels:
        return _note_figure(title, str(note))
    keys = (
        "label",
        "vehicle",
        "std_sim_mps",
        "std_emp_mps",
        "time_s",
        "length_sim_m",
        "length_emp_m",
        "traj",
    )
    for i, p in enumerate(panels):
        _require_keys(p, keys, who, i)
        _require_frame(p["traj"], _TRAJ_COLS, f"{who} (panel {i} 'traj')")
    speeds = np.concatenate([p["traj"]["speed_mps"].to_numpy(float) for p in panels])
    norm = _speed_norm(speeds, speed_range_mps)
    k = len(panels)
    fig = _new_figure(3.7 * k + 1.0, 8.0)
    axes = fig.subplots(3, k, squeeze=False)
    for j, p in enumerate(panels):
        tag = chr(97 + j)
        veh = _array(p["vehicle"], "vehicle", who)
        s_sim = _array(p["std_sim_mps"], "std_sim_mps", who)
        s_emp = _array(p["std_emp_mps"], "std_emp_mps", who)
        _same_length(who, vehicle=veh, std_sim_mps=s_sim, std_emp_mps=s_emp)
        t = _array(p["time_s"], "time_s", who)
        l_sim = _array(p["length_sim_m"], "length_sim_m", who)
        t_emp = _array(p["time_emp_s"], "time_emp_s", who) if "time_emp_s" in p else t
        l_emp = _array(p["length_emp_m"], "length_emp_m", who)
        _same_length(who, time_s=t, length_sim_m=l_sim)
        _same_length(who, time_emp_s=t_emp, length_emp_m=l_emp)
        a1, a2, a3 = axes[0, j], axes[1, j], axes[2, j]
        a1.plot(veh, s_emp, color=OKABE_ITO["blue"], marker="s", ms=4, lw=1.0, label="empirical")
        a1.plot(
            veh,
            s_sim,
            color=OKABE_ITO["vermillion"],
            marker="o",
            ms=4,
            mfc="none",
            lw=1.0,
            ls="--",
            label="simulation",
        )
        # each title wrapped to its column (row 3 is narrowed by the colour bar): titles of
        # neighbouring panels never run into each other
        width = 3.7 - 1.2 / k
        _style(
            a1,
            "car number (–)",
            "speed std (m/s)",
            _wrap_panel_title(f"({tag}1) {p['label']}", width, FS_TITLE),
        )
        _legend(a1, loc="upper left")
        a2.plot(t_emp, l_emp, color=OKABE_ITO["blue"], lw=1.1, label="empirical")
        a2.plot(t, l_sim, color=OKABE_ITO["vermillion"], lw=1.1, ls="--", label="simulation")
        _style(
            a2,
            TIME_LABEL,
            "platoon length (m)",
            _wrap_panel_title(f"({tag}2) platoon length", width, FS_TITLE),
        )
        _legend(a2, loc="best")
        _draw_spatiotemporal(a3, p["traj"], norm, _SPEED_CMAP)
        _style(
            a3,
            TIME_LABEL,
            "position (m)",
            _wrap_panel_title(f"({tag}3) simulated spatiotemporal diagram", width - 0.6, FS_TITLE),
        )
    cb = fig.colorbar(ScalarMappable(norm=norm, cmap=_SPEED_CMAP), ax=list(axes[2, :]), shrink=0.9)
    cb.set_label(SPEED_LABEL, fontsize=FS_LABEL)
    cb.ax.tick_params(labelsize=FS_TICK)
    return _finish(fig, title)


def fig11_bottleneck(
    panels: Sequence[Mapping[str, Any]],
    title: str,
    *,
    speed_range_mps: tuple[float, float] = (0.0, 25.0),
    marker_size: float = 0.6,
    max_points_per_panel: int | None = 300_000,
) -> Figure:
    """Fig. 11 — speed-coloured spatiotemporal patterns: NGSIM US101 (optional), rubberneck sims.

    Scatter of (time, position) coloured by speed, one shared colour bar "speed (m/s)" with a
    fixed 0-25 m/s scale (as the paper's colour bar), so panels are comparable.

    Parameters
    ----------
    panels
        1-4 dicts with ``label``
        (e.g. ``"(c) simulation, p_rub = 0.05, d_rub = 2.25 m/s², h_rub = 6 s"``) and either
        a ``traj`` DataFrame with ``time_s, position_m, speed_mps`` or those three keys as
        equal-length arrays. The paper has four panels: (a, b) NGSIM Lanes 1 and 5
        (present only if the user supplied NGSIM data) and (c, d) the simulations. Four
        panels are laid out 2 x 2, fewer in one row.
    title
        Figure title; prefixed with "Fig. 11 — " if it does not start so.
    speed_range_mps
        Colour-scale limits (m/s).
    marker_size
        Scatter marker area (pt²).
    max_points_per_panel
        Drawing a million markers takes Agg several seconds, so a panel with more points is
        thinned deterministically to every k-th point, k = ceil(n / max_points_per_panel)
        (the canonical table is sorted by vehicle, then time, so this thins each trajectory
        in time). ``None`` draws every point.

    Returns
    -------
    matplotlib.figure.Figure
    """
    who = "fig11_bottleneck input"
    title = _artefact_title("Fig. 11", title, who)
    panels = _panel_list(panels, who, max_n=4)
    norm = Normalize(vmin=float(speed_range_mps[0]), vmax=float(speed_range_mps[1]))
    nrows, ncols = (2, 2) if len(panels) == 4 else (1, len(panels))
    fig = _new_figure(4.6 * ncols + 1.0, 3.6 * nrows + 0.8)
    axes = fig.subplots(nrows, ncols, squeeze=False)
    for i, p in enumerate(panels):
        _require_keys(p, ("label",), who, i)
        if "traj" in p:
            df = _require_frame(
                p["traj"], ("time_s", "position_m", "speed_mps"), f"{who} (panel {i} 'traj')"
            )
            src: Mapping[str, Any] = {
                c: df[c].to_numpy(float) for c in ("time_s", "position_m", "speed_mps")
            }
        else:
            _require_keys(p, ("time_s", "position_m", "speed_mps"), who, i)
            src = p
        t = _array(src["time_s"], "time_s", who)
        x = _array(src["position_m"], "position_m", who)
        v = _array(src["speed_mps"], "speed_mps", who)
        _same_length(who, time_s=t, position_m=x, speed_mps=v)
        if max_points_per_panel is not None and t.size > max_points_per_panel:
            k = math.ceil(t.size / max(int(max_points_per_panel), 1))
            t, x, v = t[::k], x[::k], v[::k]
        ax = axes.flat[i]
        ax.scatter(t, x, c=v, cmap=_SPEED_CMAP, norm=norm, s=marker_size, marker=".", linewidths=0)
        _style(ax, TIME_LABEL, "position (m)", str(p["label"]))
        ax.grid(False)
    cb = fig.colorbar(ScalarMappable(norm=norm, cmap=_SPEED_CMAP), ax=list(axes.flat), shrink=0.9)
    cb.set_label(SPEED_LABEL, fontsize=FS_LABEL)
    cb.ax.tick_params(labelsize=FS_TICK)
    return _finish(fig, title)


def _armpse_stats_rows(
    armpse: np.ndarray, stats: pd.DataFrame | None, who: str
) -> list[tuple[str, str]]:
    if stats is None:
        a = armpse[np.isfinite(armpse)]
        values: dict[str, Any] = {
            "mean": float(a.mean()),
            "median": float(np.median(a)),
            "std": float(a.std(ddof=1)) if a.size > 1 else float("nan"),
            "min": float(a.min()),
            "max": float(a.max()),
            "n": int(a.size),
        }
    elif not isinstance(stats, pd.DataFrame):
        raise input_error(
            who, "argument 'stats'", type(stats).__name__, "a pandas DataFrame or None"
        )
    elif {"statistic", "value"} <= set(stats.columns):
        values = dict(zip(stats["statistic"].astype(str), stats["value"], strict=True))
    elif len(stats) == 1:
        values = {str(c): stats[c].iloc[0] for c in stats.columns}
    else:
        raise input_error(
            who,
            "argument 'stats'",
            f"{len(stats)} rows with columns {', '.join(map(str, stats.columns))}",
            "one row with columns mean, median, std, min, max, n, or columns statistic, value",
        )
    out = []
    for key, val in values.items():
        if key == "n" or isinstance(val, (int, np.integer)):
            txt = _format_cell(int(val) if pd.notna(val) else val, "{:.0f}")
        else:
            txt = _format_cell(val, "{:.4f}")
        out.append((key, txt))
    return out


def fig12_armpse(armpse: Any, stats: pd.DataFrame | None, title: str) -> Figure:
    """Fig. 12 — (a) distribution of ARMPSE (Eq. (29)) over the pairs, (b) its statistics.

    Parameters
    ----------
    armpse
        One ARMPSE per leader-follower pair (dimensionless; NaN ignored).
    stats
        The statistics shown in (b): a one-row DataFrame (columns e.g. ``mean, median, std,
        min, max, n``, shown in that order) or a two-column ``statistic, value`` table; ``None``
        computes mean, median, std (ddof = 1), min, max and n from ``armpse``.
    title
        Figure title; prefixed with "Fig. 12 — " if it does not start so.

    Returns
    -------
    matplotlib.figure.Figure
        (a) histogram axes; (b) an axis-off axes holding a two-column table.
    """
    who = "fig12_armpse input"
    title = _artefact_title("Fig. 12", title, who)
    a = _array(armpse, "armpse", who)
    rows = _armpse_stats_rows(a, stats, who)
    finite = a[np.isfinite(a)]
    nbins = int(min(40, max(5, math.ceil(math.sqrt(finite.size)))))
    fig = _new_figure(9.0, 4.2)
    ax_h, ax_t = fig.subplots(1, 2, width_ratios=[2.2, 1.0])
    ax_h.hist(finite, bins=nbins, color=OKABE_ITO["blue"], edgecolor="white", linewidth=0.6)
    _style(
        ax_h,
        "ARMPSE (–)",
        "number of pairs (count)",
        f"(a) distribution of ARMPSE (n = {finite.size})",
    )
    ax_t.set_axis_off()
    ax_t.set_title("(b) statistics of ARMPSE", fontsize=FS_TITLE)
    tab = ax_t.table(
        cellText=[["statistic", "value"]] + [[k, v] for k, v in rows],
        cellLoc="center",
        bbox=Bbox.from_bounds(0.05, 0.1, 0.9, 0.8),
    )
    tab.auto_set_font_size(False)
    tab.set_fontsize(10)
    for (r, _c), cell in tab.get_celld().items():
        cell.set_edgecolor("#888888")
        if r == 0:
            cell.set_facecolor("#E8E8E8")
            cell.get_text().set_fontweight("bold")
    return _finish(fig, title)


_FIG13_KEYS = (
    "label",
    "time_s",
    "spacing_obs_m",
    "spacing_sim_mean_m",
    "spacing_q05_m",
    "spacing_q95_m",
    "speed_obs_mps",
    "speed_sim_mean_mps",
    "speed_q05_mps",
    "speed_q95_mps",
)


def fig13_trajectory(panels: Sequence[Mapping[str, Any]], title: str) -> Figure:
    """Fig. 13 — spacing and speed of simulated followers vs the real ones (Sect. 6.3).

    As in the paper: real data as a blue line, mean of the simulated runs as a red
    (vermillion) line, the 5-95 % band of the runs as a grey area. One column per pair,
    spacing (m) on top, speed (m/s) below.

    Parameters
    ----------
    panels
        1-4 dicts with ``label`` (pair and calibrated parameters) and equal-length arrays
        ``time_s, spacing_obs_m, spacing_sim_mean_m, spacing_q05_m, spacing_q95_m,
        speed_obs_mps, speed_sim_mean_mps, speed_q05_mps, speed_q95_mps``.
    title
        Figure title; prefixed with "Fig. 13 — " if it does not start so.

    Returns
    -------
    matplotlib.figure.Figure
    """
    who = "fig13_trajectory input"
    title = _artefact_title("Fig. 13", title, who)
    panels = _panel_list(panels, who, max_n=4)
    k = len(panels)
    fig = _new_figure(5.0 * k + 0.5, 6.2)
    axes = fig.subplots(2, k, squeeze=False, sharex="col")
    for j, p in enumerate(panels):
        _require_keys(p, _FIG13_KEYS, who, j)
        arr = {key: _array(p[key], key, who) for key in _FIG13_KEYS[1:]}
        _same_length(who, **arr)
        t = arr["time_s"]
        for r, (qty, unit) in enumerate((("spacing", "m"), ("speed", "mps"))):
            ax = axes[r, j]
            ax.fill_between(
                t,
                arr[f"{qty}_q05_{unit}"],
                arr[f"{qty}_q95_{unit}"],
                color=_GREY_BAND,
                alpha=0.8,
                linewidth=0,
                label="simulation 5–95 % band",
            )
            ax.plot(t, arr[f"{qty}_obs_{unit}"], color=OKABE_ITO["blue"], lw=1.3, label="real data")
            ax.plot(
                t,
                arr[f"{qty}_sim_mean_{unit}"],
                color=OKABE_ITO["vermillion"],
                lw=1.2,
                ls="--",
                label="simulation mean",
            )
            ylabel = "spacing (m)" if qty == "spacing" else SPEED_LABEL
            ptitle = f"({chr(97 + j)}) {p['label']}" if r == 0 else None
            _style(ax, TIME_LABEL if r == 1 else None, ylabel, ptitle)
            _legend(ax, loc="best")
    return _finish(fig, title)

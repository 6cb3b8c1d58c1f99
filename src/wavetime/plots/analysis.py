"""Figures of the data analysis (section 3): Figs. 3-8, the Newell RMSPE landscape, the
w-sensitivity plot."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import pandas as pd
from matplotlib.cm import ScalarMappable
from matplotlib.figure import Figure

from ..errors import input_error
from ._shared import (
    _SPEED_CMAP,
    _TRAJ_COLS,
    FS_LABEL,
    FS_TICK,
    OKABE_ITO,
    SPEED_LABEL,
    TAU_TILDE,
    TIME_LABEL,
    XI,
    _array,
    _artefact_title,
    _check_title,
    _color,
    _draw_spatiotemporal,
    _finish,
    _grid,
    _legend,
    _new_figure,
    _note_figure,
    _panel_list,
    _require_frame,
    _require_keys,
    _same_length,
    _speed_norm,
    _style,
    _vehicle_colors,
)

# Symbol and unit of the Vasicek parameters of Eq. (7) (xi is dimensionless).
_PARAM_SYMBOL_UNIT: dict[str, tuple[str, str]] = {
    "alpha": (r"$\alpha$", "1/s"),
    "mu": (r"$\mu$", "s/s"),
    "sigma": (r"$\sigma$", r"s$^{-1/2}$"),
}


def fig03_spatiotemporal(
    traj: pd.DataFrame,
    title: str,
    *,
    speed_range_mps: tuple[float, float] | None = None,
) -> Figure:
    """Fig. 3 — experimental spatiotemporal diagram(s): x(t) of every vehicle, coloured by speed.

    Parameters
    ----------
    traj
        Canonical trajectory table (``vehicle, time_s, position_m, speed_mps``; optional
        ``run``). With several runs in a ``run`` column, one panel per run (in order of first
        appearance, at most 6), like the paper's (a)-(c) for v_leading = 50, 40, 30 km/h.
    title
        Figure title (data set / runs); prefixed with "Fig. 3 — " if it does not start so.
    speed_range_mps
        Colour scale limits; default 0 … ceil(max speed).

    Returns
    -------
    matplotlib.figure.Figure
        Panels of position (m) vs time (s); one shared colour bar "speed (m/s)".
    """
    who = "fig03_spatiotemporal input"
    title = _artefact_title("Fig. 3", title, who)
    traj = _require_frame(traj, _TRAJ_COLS, who)
    runs = list(pd.unique(traj["run"])) if "run" in traj.columns else [None]
    if len(runs) > 6:
        raise input_error(
            who, "column 'run'", f"{len(runs)} runs", "at most 6 runs (one panel each)"
        )
    norm = _speed_norm(traj["speed_mps"].to_numpy(float), speed_range_mps)
    nrows, ncols = _grid(len(runs), 3)
    fig = _new_figure(4.0 * ncols + 1.2, 3.4 * nrows + 0.8)
    axes = fig.subplots(nrows, ncols, squeeze=False)
    for i, run in enumerate(runs):
        ax = axes.flat[i]
        sub = traj if run is None else traj[traj["run"] == run]
        _draw_spatiotemporal(ax, sub, norm, _SPEED_CMAP)
        label = None if run is None else f"({chr(97 + i)}) run {run}"
        _style(ax, TIME_LABEL, "position (m)", label)
    for ax in list(axes.flat)[len(runs) :]:
        ax.set_axis_off()
    cb = fig.colorbar(ScalarMappable(norm=norm, cmap=_SPEED_CMAP), ax=list(axes.flat), shrink=0.9)
    cb.set_label(SPEED_LABEL, fontsize=FS_LABEL)
    cb.ax.tick_params(labelsize=FS_TICK)
    return _finish(fig, title)


# --------------------------------------------------------------------------------------------
# wave travel time (Figs. 4-8, 14)
# --------------------------------------------------------------------------------------------

_TAU_PANEL_KEYS = (
    "label",
    "time_s",
    "tau_tilde_s",
    "v_leader_mps",
    "v_follower_mps",
    "leader_speed_std_mps",
    "tau_tilde_std_s",
)


def fig_tau_tilde_pairs(
    panels: Sequence[Mapping[str, Any]], title: str, *, note: str | None = None
) -> Figure:
    """Figs. 4-6 — :math:`\\tilde\\tau_n(t)`, :math:`v_n(t)`, :math:`v_{n-1}(t)` of follower pairs.

    :math:`\\tilde\\tau_n(t)` is the wave travel time of Eqs. (4)-(5) (Fig. 1), on the left axis
    in s; the leader's and follower's speeds on a twin right axis in m/s. Each panel title
    quotes the standard deviation of the leader's speed and of the follower's
    :math:`\\tilde\\tau_n(t)`, as the captions of Figs. 4-6 do.

    Parameters
    ----------
    panels
        1-8 dicts with keys ``label`` (e.g. ``"(a) run p101, follower 2"``), ``time_s``,
        ``tau_tilde_s``, ``v_leader_mps``, ``v_follower_mps`` (equal-length arrays; NaN allowed,
        drawn as gaps) and the scalars ``leader_speed_std_mps``, ``tau_tilde_std_s``.
    title
        Figure title naming the artefact,
        e.g. ``"Fig. 4 — pairs with a fluctuating leader (Hefei)"``.
    note
        With no panel (no window qualified), the figure shows this text instead.

    Returns
    -------
    matplotlib.figure.Figure
        Panels in a grid of at most two columns.
    """
    who = "fig_tau_tilde_pairs input"
    title = _check_title(title, who)
    panels = _panel_list(panels, who, min_n=0 if note else 1, max_n=8)
    if not panels:
        return _note_figure(title, str(note))
    nrows, ncols = _grid(len(panels), 2)
    fig = _new_figure(5.6 * ncols, 3.0 * nrows + 0.7)
    axes = fig.subplots(nrows, ncols, squeeze=False)
    for i, p in enumerate(panels):
        _require_keys(p, _TAU_PANEL_KEYS, who, i)
        t = _array(p["time_s"], "time_s", who)
        tau = _array(p["tau_tilde_s"], "tau_tilde_s", who)
        vl = _array(p["v_leader_mps"], "v_leader_mps", who)
        vf = _array(p["v_follower_mps"], "v_follower_mps", who)
        _same_length(who, time_s=t, tau_tilde_s=tau, v_leader_mps=vl, v_follower_mps=vf)
        ax = axes.flat[i]
        h1 = ax.plot(t, tau, color=OKABE_ITO["black"], lw=1.3, label=TAU_TILDE)[0]
        ax2 = ax.twinx()
        h2 = ax2.plot(
            t, vl, color=OKABE_ITO["orange"], lw=1.1, ls="--", label=r"$v_{n-1}(t)$ leader"
        )[0]
        h3 = ax2.plot(t, vf, color=OKABE_ITO["blue"], lw=1.1, label=r"$v_n(t)$ follower")[0]
        std_txt = (
            f"std($v_{{n-1}}$) = {float(p['leader_speed_std_mps']):.2f} m/s, "
            f"std($\\tilde{{\\tau}}_n$) = {float(p['tau_tilde_std_s']):.2f} s"
        )
        _style(ax, TIME_LABEL, TAU_TILDE + " (s)", f"{p['label']}\n{std_txt}")
        ax2.set_ylabel(SPEED_LABEL, fontsize=FS_LABEL)
        ax2.tick_params(labelsize=FS_TICK)
        _legend(ax2, [h1, h2, h3], loc="best")  # on the twin: it is drawn last, so on top
    for ax in list(axes.flat)[len(panels) :]:
        ax.set_axis_off()
    return _finish(fig, title)


def fig07_xi(panels: Sequence[Mapping[str, Any]], title: str, *, note: str | None = None) -> Figure:
    """Fig. 7 — time series of ξ (Sect. 3.2).

    :math:`\\xi_n(t) = (\\tilde\\tau_n(t) - \\tilde\\tau_n(t-dt))/dt`.

    Parameters
    ----------
    panels
        1-6 dicts with keys ``label``, ``time_s``, ``xi`` (equal-length arrays; NaN allowed).
        Stacked vertically; a zero line marks the level :math:`\\xi_n` oscillates around.
    title
        Figure title; prefixed with "Fig. 7 — " if it does not start so.
    note
        With no panel (no window qualified), the figure shows this text instead.

    Returns
    -------
    matplotlib.figure.Figure
    """
    who = "fig07_xi input"
    title = _artefact_title("Fig. 7", title, who)
    panels = _panel_list(panels, who, min_n=0 if note else 1, max_n=6)
    if not panels:
        return _note_figure(title, str(note))
    fig = _new_figure(9.0, 1.9 * len(panels) + 0.8)
    axes = fig.subplots(len(panels), 1, squeeze=False)[:, 0]
    for i, (ax, p) in enumerate(zip(axes, panels, strict=True)):
        _require_keys(p, ("label", "time_s", "xi"), who, i)
        t = _array(p["time_s"], "time_s", who)
        xi = _array(p["xi"], "xi", who)
        _same_length(who, time_s=t, xi=xi)
        ax.axhline(0.0, color=OKABE_ITO["vermillion"], lw=0.8, ls="--")
        ax.plot(t, xi, color=OKABE_ITO["blue"], lw=0.8)
        _style(ax, TIME_LABEL, XI + " (s/s)", str(p["label"]))
    return _finish(fig, title)


def fig08_oscillation(
    traj: pd.DataFrame,
    tau: pd.DataFrame,
    title: str,
    *,
    split_time_s: float | None = None,
) -> Figure:
    """Fig. 8 — one oscillation interval of the 5-car platoon: trajectories, speeds and τ̃.

    Panel (a): trajectories with the position relocated to start from zero — one offset for
    the whole platoon (the smallest position at the first sample, i.e. the rear car's start),
    so spacings are preserved (our reading of "relocated position that starts from zero").
    Panels (c): speeds of all vehicles (m/s) and :math:`\\tilde\\tau_n(t)` of the followers (s),
    sharing the time axis; a vehicle has the same colour in every panel.

    Parameters
    ----------
    traj
        Canonical trajectory table of the interval (``vehicle, time_s, position_m, speed_mps``).
    tau
        ``time_s, follower, tau_tilde_s`` (the wave-travel-time table of the run); with a
        ``segment`` column each segment is drawn as its own line (no line across gaps).
    title
        Figure title; prefixed with "Fig. 8 — " if it does not start so.
    split_time_s
        Optional time of the dashed line separating the oscillation from the stationary flow.

    Returns
    -------
    matplotlib.figure.Figure
    """
    who = "fig08_oscillation input"
    title = _artefact_title("Fig. 8", title, who)
    traj = _require_frame(traj, _TRAJ_COLS, who)
    tau = _require_frame(tau, ("time_s", "follower", "tau_tilde_s"), who)
    for name, frame in (("traj", traj), ("tau", tau)):
        if "run" in frame.columns and frame["run"].nunique() > 1:
            raise input_error(
                who,
                f"'{name}' column 'run'",
                f"{frame['run'].nunique()} runs",
                "one run (one interval)",
            )
    vehicles = sorted(int(v) for v in pd.unique(traj["vehicle"]))
    followers = sorted(int(v) for v in pd.unique(tau["follower"]))
    colors = dict(
        zip(
            sorted(set(vehicles) | set(followers)),
            _vehicle_colors(len(set(vehicles) | set(followers))),
            strict=True,
        )
    )
    t0 = traj["time_s"].min()
    origin = float(traj.loc[traj["time_s"] == t0, "position_m"].min())

    fig = _new_figure(9.0, 7.8)
    ax_a, ax_v, ax_t = fig.subplots(3, 1, sharex=True, height_ratios=[1.3, 1.0, 1.0])
    for veh in vehicles:
        g = traj[traj["vehicle"] == veh].sort_values("time_s", kind="stable")
        ax_a.plot(
            g["time_s"], g["position_m"] - origin, color=colors[veh], lw=1.1, label=f"vehicle {veh}"
        )
        ax_v.plot(g["time_s"], g["speed_mps"], color=colors[veh], lw=1.0, label=f"vehicle {veh}")
    for fol in followers:
        g = tau[tau["follower"] == fol]
        parts = (
            [g] if "segment" not in g.columns else [s for _, s in g.groupby("segment", sort=True)]
        )
        for j, part in enumerate(parts):  # one line per segment: no line across the gaps
            part = part.sort_values("time_s", kind="stable")
            ax_t.plot(
                part["time_s"],
                part["tau_tilde_s"],
                color=colors[fol],
                lw=1.0,
                label=f"follower {fol}" if j == 0 else None,
            )
    _style(
        ax_a,
        None,
        "relocated position (m)",
        "(a) trajectories, position relocated to start from 0 m",
    )
    _style(ax_v, None, SPEED_LABEL, "(c) speeds")
    _style(
        ax_t,
        TIME_LABEL,
        TAU_TILDE + " (s)",
        r"(c) wave travel time $\tilde{\tau}_n(t)$ of the followers",
    )
    for ax in (ax_a, ax_v, ax_t):
        if split_time_s is not None:
            ax.axvline(float(split_time_s), color=OKABE_ITO["black"], ls="--", lw=1.0)
        _legend(ax, loc="best", ncols=2 if len(vehicles) > 4 else 1)
    return _finish(fig, title)


# --------------------------------------------------------------------------------------------
# supplementary studies
# --------------------------------------------------------------------------------------------


def rmspe_landscape_plot(
    tau_grid_s: Any,
    w_grid_mps: Any,
    rmspe: Any,
    best: tuple[float, ...],
    title: str,
) -> Figure:
    """log10 RMSPE of Newell's model (Eq. (6)) over a (τ, w) grid, optimum marked.

    Used by the Newell identifiability study (is the calibrated (τ, w) of Eqs. (1)-(3) a
    well-defined minimum, or a valley?).

    Parameters
    ----------
    tau_grid_s
        Grid of τ (s), length ``n_tau``, strictly increasing.
    w_grid_mps
        Grid of w (m/s), length ``n_w``, strictly increasing.
    rmspe
        2-D array of shape ``(n_tau, n_w)``: ``rmspe[i, j]`` at ``tau_grid_s[i]``,
        ``w_grid_mps[j]``.
        Non-positive or non-finite cells are left blank (grey).
    best
        ``(tau_s, w_mps)`` or ``(tau_s, w_mps, rmspe)`` of the optimum, marked with a cross.
    title
        Figure title (data set, run, pair).

    Returns
    -------
    matplotlib.figure.Figure
    """
    who = "rmspe_landscape_plot input"
    title = _check_title(title, who)
    tg = _array(tau_grid_s, "tau_grid_s", who)
    wg = _array(w_grid_mps, "w_grid_mps", who)
    for name, g in (("tau_grid_s", tg), ("w_grid_mps", wg)):
        if g.size < 2 or not np.all(np.diff(g) > 0):
            raise input_error(
                who,
                f"'{name}'",
                f"{g.size} values, not strictly increasing",
                "a strictly increasing grid of at least 2 values",
            )
    r = np.asarray(rmspe, dtype=float)
    if r.shape != (tg.size, wg.size):
        raise input_error(
            who,
            "'rmspe'",
            f"shape {r.shape}",
            f"shape (len(tau_grid_s), len(w_grid_mps)) = {(tg.size, wg.size)}",
        )
    with np.errstate(divide="ignore", invalid="ignore"):
        logr = np.where(np.isfinite(r) & (r > 0), np.log10(np.where(r > 0, r, 1.0)), np.nan)
    if not np.isfinite(logr).any():
        raise input_error(
            who, "'rmspe'", "no positive finite value", "at least one positive finite RMSPE"
        )
    try:
        b_tau, b_w = float(best[0]), float(best[1])
    except (TypeError, ValueError, IndexError):
        raise input_error(
            who, "argument 'best'", repr(best), "a tuple (tau_s, w_mps[, rmspe])"
        ) from None
    fig = _new_figure(7.0, 5.2)
    ax = fig.subplots()
    ax.set_facecolor("#DDDDDD")
    mesh = ax.pcolormesh(tg, wg, logr.T, cmap="viridis", shading="nearest")
    if np.isfinite(logr).sum() >= 4 and min(tg.size, wg.size) >= 2:
        levels = np.linspace(np.nanmin(logr), np.nanmax(logr), 8)
        if np.ptp(levels) > 0:
            ax.contour(
                tg, wg, np.ma.masked_invalid(logr.T), levels=levels, colors="white", linewidths=0.5
            )
    best_txt = f"optimum τ = {b_tau:.2f} s, w = {b_w:.2f} m/s"
    if len(best) > 2:
        best_txt += f", RMSPE = {float(best[2]):.4f}"
    ax.plot(
        [b_tau],
        [b_w],
        marker="X",
        ms=11,
        color=OKABE_ITO["vermillion"],
        mec="white",
        mew=1.2,
        ls="none",
        label=best_txt,
    )
    _style(ax, r"$\tau$ (s)", r"$w$ (m/s)", r"$\log_{10}$ RMSPE of Newell's model, Eq. (6)")
    ax.grid(False)
    _legend(ax, loc="upper right")
    cb = fig.colorbar(mesh, ax=ax)
    cb.set_label(r"$\log_{10}$ RMSPE (–)", fontsize=FS_LABEL)
    cb.ax.tick_params(labelsize=FS_TICK)
    return _finish(fig, title)


def sensitivity_plot(df: pd.DataFrame, title: str) -> Figure:
    """Medians of the Vasicek α, μ, σ (Eq. (14)) vs a scaling factor applied to w.

    A robustness check: τ̃ (Eqs. (4)-(5)) depends on the calibrated wave speed w, so the
    whole chain τ̃ → ξ → (α, μ, σ) is rerun with w scaled; a dashed line marks scale 1.

    Parameters
    ----------
    df
        Columns ``w_scale, parameter, median`` (long format). ``parameter`` values ``alpha``,
        ``mu``, ``sigma`` come first, with their units (1/s, s/s, s^-1/2); any other
        parameter gets its own panel with the name as label and unit "(as estimated)".
    title
        Figure title (data set, rule).

    Returns
    -------
    matplotlib.figure.Figure
        One small panel per parameter.
    """
    who = "sensitivity_plot input"
    title = _check_title(title, who)
    df = _require_frame(df, ("w_scale", "parameter", "median"), who)
    present = [str(p) for p in pd.unique(df["parameter"])]
    order = [p for p in ("alpha", "mu", "sigma") if p in present] + [
        p for p in present if p not in ("alpha", "mu", "sigma")
    ]
    if len(order) > 6:
        raise input_error(
            who, "column 'parameter'", f"{len(order)} parameters", "at most 6 parameters"
        )
    fig = _new_figure(3.6 * len(order) + 0.4, 3.6)
    axes = fig.subplots(1, len(order), squeeze=False)[0]
    for i, (ax, par) in enumerate(zip(axes, order, strict=True)):
        g = df[df["parameter"].astype(str) == par].sort_values("w_scale", kind="stable")
        x = _array(g["w_scale"], "w_scale", who)
        y = _array(g["median"], "median", who, finite_some=False)
        sym, unit = _PARAM_SYMBOL_UNIT.get(par, (par, "as estimated"))
        ax.plot(x, y, color=_color(i), marker="o", ms=4, lw=1.2)
        ax.axvline(1.0, color=OKABE_ITO["black"], ls="--", lw=0.8)
        _style(ax, "w scaling factor (–)", f"median {sym} ({unit})", f"({chr(97 + i)}) {sym}")
    return _finish(fig, title)

"""Tests of wavetime.plots: labels with units, titles, table contents, reproducible PNG bytes."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from matplotlib.collections import LineCollection, PathCollection, PolyCollection
from matplotlib.colors import to_hex
from matplotlib.figure import Figure

from wavetime import plots as P
from wavetime.errors import WavetimeInputError
from wavetime.meta import save_png

UNIT = re.compile(r"\(.+\)\s*$")


# ------------------------------------------------------------------------------------------
# synthetic inputs (small, deterministic)
# ------------------------------------------------------------------------------------------


def traj_df(
    n_veh: int = 3, n_t: int = 21, dt: float = 0.5, v0: float = 10.0, run: str | None = None
) -> pd.DataFrame:
    t = np.arange(n_t) * dt
    frames = []
    for k in range(1, n_veh + 1):
        v = v0 + np.sin(t / 3.0 - k)
        x = 100.0 - 20.0 * k + np.cumsum(v) * dt
        frames.append(pd.DataFrame({"vehicle": k, "time_s": t, "position_m": x, "speed_mps": v}))
    df = pd.concat(frames, ignore_index=True)
    if run is not None:
        df.insert(0, "run", run)
    return df


T = np.arange(0.0, 10.0, 0.5)


def tau_panel(label: str = "(a) run p101, follower 2") -> dict:
    return dict(
        label=label,
        time_s=T,
        tau_tilde_s=1.2 + 0.1 * np.sin(T),
        v_leader_mps=11 + np.sin(T),
        v_follower_mps=11 + np.sin(T - 0.5),
        leader_speed_std_mps=1.96,
        tau_tilde_std_s=0.59,
    )


def fig13_panel(label: str = "run r1, follower 2") -> dict:
    base = 20 + np.sin(T)
    spd = 10 + np.cos(T)
    return dict(
        label=label,
        time_s=T,
        spacing_obs_m=base,
        spacing_sim_mean_m=base + 0.1,
        spacing_q05_m=base - 1,
        spacing_q95_m=base + 1,
        speed_obs_mps=spd,
        speed_sim_mean_mps=spd + 0.1,
        speed_q05_mps=spd - 0.5,
        speed_q95_mps=spd + 0.5,
    )


def fig10_panel(label: str = "v_leading = 50 km/h") -> dict:
    veh = np.arange(1, 4)
    return dict(
        label=label,
        vehicle=veh,
        std_sim_mps=0.2 * np.sqrt(veh),
        std_emp_mps=0.25 * np.sqrt(veh),
        time_s=T,
        length_sim_m=50 + T,
        length_emp_m=52 + T,
        traj=traj_df(),
    )


def bottleneck_panel(label: str) -> dict:
    t = np.repeat(np.arange(5.0), 4)
    x = np.tile(np.arange(4.0) * 100, 5)
    return dict(label=label, time_s=t, position_m=x, speed_mps=(t + x / 100) * 2)


def all_figures(only: set[str] | None = None) -> dict[str, Figure]:
    """One figure from every public function (used by the generic checks); ``only`` picks some."""
    t1 = pd.DataFrame(
        {
            "n": [624, 624, 624],
            "median": [0.265, 0.001, 0.035],
            "mean": [0.432, 0.001, 0.042],
            "std": [0.511, 0.008, 0.029],
            "mean_abs_t": [73.6, 5.1, 859.3],
        },
        index=["alpha", "mu", "sigma"],
    )
    tau_tab = pd.DataFrame(
        {
            "time_s": np.tile(np.arange(21) * 0.5, 2),
            "follower": np.repeat([2, 3], 21),
            "tau_tilde_s": np.linspace(1, 1.5, 42),
        }
    )
    sens = pd.DataFrame(
        [(s, p, 0.1 * s) for s in (0.9, 1.0, 1.1) for p in ("sigma", "alpha")],
        columns=["w_scale", "parameter", "median"],
    )
    tg, wg = np.linspace(0.5, 2.0, 4), np.linspace(3.0, 7.0, 5)
    makers = {
        "table": lambda: P.render_table(
            t1, "Table 1 — Statistics (Hefei)", notes="2 series excluded"
        ),
        "fig03": lambda: P.fig03_spatiotemporal(traj_df(), "Hefei run p101"),
        "fig04": lambda: P.fig_tau_tilde_pairs([tau_panel()], "Fig. 4 — Hefei pairs"),
        "fig07": lambda: P.fig07_xi(
            [dict(label="(a) run p101, follower 2", time_s=T, xi=0.01 * np.sin(T))], "Hefei"
        ),
        "fig08": lambda: P.fig08_oscillation(
            traj_df(), tau_tab, "5-car platoon, interval 1", split_time_s=5.0
        ),
        "fig09": lambda: P.fig09_sqrt_n(
            np.arange(5), 0.3 * np.sqrt(np.arange(5)) + 0.01, 0.3 * np.sqrt(np.arange(5)), "40 km/h"
        ),
        "fig10": lambda: P.fig10_platoon([fig10_panel()], "platoon"),
        "fig11": lambda: P.fig11_bottleneck(
            [bottleneck_panel("(c) sim"), bottleneck_panel("(d) sim")], "rubberneck"
        ),
        "fig12": lambda: P.fig12_armpse(np.linspace(0.01, 0.05, 9), None, "5-car platoon"),
        "fig13": lambda: P.fig13_trajectory([fig13_panel()], "5-car platoon"),
        "fig14": lambda: P.fig14_ssa(
            T,
            11 + np.sin(T),
            11 + np.cos(T),
            20 + T,
            1.2 + 0 * T,
            0.01 * np.sin(T),
            0.71,
            0.022,
            "SSA",
        ),
        "landscape": lambda: P.rmspe_landscape_plot(
            tg, wg, 0.01 + np.add.outer(tg, wg) / 10, (1.0, 5.0), "Newell landscape, p101 f2"
        ),
        "sensitivity": lambda: P.sensitivity_plot(sens, "Robustness to w"),
    }
    return {k: make() for k, make in makers.items() if only is None or k in only}


@pytest.fixture(scope="module")
def figures() -> dict[str, Figure]:
    return all_figures()


def data_axes(fig: Figure):
    return [ax for ax in fig.axes if ax.axison and not hasattr(ax, "_colorbar")]


def colorbar_axes(fig: Figure):
    return [ax for ax in fig.axes if hasattr(ax, "_colorbar")]


def suptitle(fig: Figure) -> str:
    return fig._suptitle.get_text() if fig._suptitle is not None else ""


# ------------------------------------------------------------------------------------------
# generic checks: every figure
# ------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "name",
    [
        "fig03",
        "fig04",
        "fig07",
        "fig08",
        "fig09",
        "fig10",
        "fig11",
        "fig12",
        "fig13",
        "fig14",
        "landscape",
        "sensitivity",
    ],
)
def test_every_axis_labelled_with_unit_and_titled(figures, name):
    fig = figures[name]
    assert suptitle(fig).strip()
    axes = data_axes(fig)
    assert axes
    for ax in axes:
        ylab = ax.get_ylabel()
        assert ylab and UNIT.search(ylab), (name, ylab)
        # x label on this axes, or on an axes sharing its x axis (stacked panels)
        xlabels = [a.get_xlabel() for a in ax.get_shared_x_axes().get_siblings(ax)]
        assert any(x and UNIT.search(x) for x in xlabels), (name, xlabels)
    for cax in colorbar_axes(fig):
        lab = cax.get_ylabel() or cax.get_xlabel()
        assert UNIT.search(lab), (name, lab)
    w, h = fig.get_size_inches()
    assert w <= 12 and h <= 8 and fig.dpi == 120


def curves(ax) -> list[tuple[np.ndarray, np.ndarray]]:
    """(x, y) of the data lines of an axes (reference lines, axhline/axvline, have 2 points)."""
    return [
        (np.asarray(ln.get_xdata(), float), np.asarray(ln.get_ydata(), float))
        for ln in ax.lines
        if len(ln.get_xdata()) > 2
    ]


def _expected_curves() -> dict[str, list[list[tuple[np.ndarray, np.ndarray]]]]:
    """What all_figures() draws, per data axes, recomputed from its inputs (not from the plots)."""
    n = np.arange(5.0)
    veh = np.arange(1.0, 4.0)
    base, spd = 20 + np.sin(T), 10 + np.cos(T)
    s = np.array([0.9, 1.0, 1.1])
    return {
        "fig04": [[(T, 1.2 + 0.1 * np.sin(T))], [(T, 11 + np.sin(T)), (T, 11 + np.sin(T - 0.5))]],
        "fig07": [[(T, 0.01 * np.sin(T))]],
        "fig09": [[(n, 0.3 * np.sqrt(n)), (n, 0.3 * np.sqrt(n) + 0.01)]],
        "fig10": [
            [(veh, 0.25 * np.sqrt(veh)), (veh, 0.2 * np.sqrt(veh))],  # empirical, simulated
            [(T, 52 + T), (T, 50 + T)],
            [],  # (a3): a LineCollection, checked in the Fig. 3 test
        ],
        "fig13": [[(T, base), (T, base + 0.1)], [(T, spd), (T, spd + 0.1)]],
        "fig14": [
            [(T, 11 + np.sin(T)), (T, 11 + np.cos(T))],
            [(T, 1.2 + 0 * T)],
            [(T, 0.01 * np.sin(T))],
            [(T, 20 + T)],  # spacing, on the twin axis of (a)
        ],
        "sensitivity": [[(s, 0.1 * s)], [(s, 0.1 * s)]],
    }


@pytest.mark.parametrize("name", sorted(_expected_curves()))
def test_plotted_data_equal_the_input(figures, name):
    expected = _expected_curves()[name]
    axes = data_axes(figures[name])
    assert len(axes) == len(expected), name
    for i, (ax, want) in enumerate(zip(axes, expected, strict=True)):
        got = curves(ax)
        assert len(got) == len(want), (name, i)
        for (gx, gy), (wx, wy) in zip(got, want, strict=True):
            np.testing.assert_allclose(gx, wx, err_msg=f"{name} axes {i} x")
            np.testing.assert_allclose(gy, wy, err_msg=f"{name} axes {i} y")


@pytest.mark.parametrize(
    "name,prefix",
    [
        ("fig03", "Fig. 3 — "),
        ("fig04", "Fig. 4 — Hefei"),
        ("fig07", "Fig. 7 — "),
        ("fig08", "Fig. 8 — "),
        ("fig09", "Fig. 9 — "),
        ("fig10", "Fig. 10 — "),
        ("fig11", "Fig. 11 — "),
        ("fig12", "Fig. 12 — "),
        ("fig13", "Fig. 13 — "),
        ("fig14", "Fig. 14 — "),
    ],
)
def test_titles_name_the_paper_artefact(figures, name, prefix):
    assert suptitle(figures[name]).startswith(prefix)


def test_existing_figure_prefix_not_doubled():
    fig = P.fig09_sqrt_n([0, 1], [0, 0.3], [0, 0.3], "Fig. 9 — 40 km/h")
    assert suptitle(fig) == "Fig. 9 — 40 km/h"


@pytest.mark.slow
def test_png_bytes_reproducible(figures, tmp_path: Path):
    # Every figure saved twice; the layout-sensitive ones (table, colour bars, twin axes —
    # constrained layout alone is not idempotent there) also rebuilt from the same inputs.
    rebuilt = all_figures(only={"table", "fig03", "fig04", "fig10", "fig14"})
    for name, fig in figures.items():
        p1, p2 = tmp_path / f"{name}1.png", tmp_path / f"{name}2.png"
        save_png(fig, p1)
        save_png(fig, p2)
        assert p1.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert p1.read_bytes() == p2.read_bytes(), name
        if name in rebuilt:
            p3 = tmp_path / f"{name}3.png"
            save_png(rebuilt[name], p3)
            assert p1.read_bytes() == p3.read_bytes(), name


@pytest.mark.slow
def test_png_bytes_same_in_a_fresh_process(figures, tmp_path: Path):
    # Snakemake runs every job in its own process: bytes must not depend on process state
    # (hash salt, caches). fig14 has twin axes, the least stable layout.
    here = tmp_path / "here.png"
    save_png(figures["fig14"], here)
    there = tmp_path / "there.png"
    code = (
        f"import sys; sys.path.insert(0, {str(Path(__file__).parent)!r}); import test_plots as t; "
        "from wavetime.meta import save_png; "
        f"save_png(t.all_figures(only={{'fig14'}})['fig14'], {str(there)!r})"
    )
    env = {**os.environ, "PYTHONHASHSEED": "12345"}
    subprocess.run([sys.executable, "-c", code], check=True, env=env, timeout=60)
    assert here.read_bytes() == there.read_bytes()


# ------------------------------------------------------------------------------------------
# render_table
# ------------------------------------------------------------------------------------------


def table_texts(fig: Figure) -> dict[tuple[int, int], str]:
    tables = [t for ax in fig.axes for t in ax.tables]
    assert len(tables) == 1
    return {k: c.get_text().get_text() for k, c in tables[0].get_celld().items()}


def test_render_table_table1_layout_and_every_cell():
    df = pd.DataFrame(
        {
            "n": [624, 624, 624],
            "median": [0.265, 0.001, 0.035],
            "mean": [0.432, 0.0012, 0.042],
            "std": [0.511, 0.008, np.nan],
            "mean_abs_t": [73.6, 5.1, 859.3],
        },
        index=["alpha", "mu", "sigma"],
    )
    fig = P.render_table(
        df,
        "Table 1 — Statistics of μ, α and σ (Hefei)",
        float_format={"mean_abs_t": "{:.1f}"},
        notes="2 series excluded: eta1 outside (0,1)",
    )
    cells = table_texts(fig)
    assert [cells[(0, j)] for j in range(6)] == [
        "",
        "Sample size",
        "Median",
        "Mean",
        "Std",
        "Mean (|t|-statistic)",
    ]
    assert [cells[(i, 0)] for i in (1, 2, 3)] == [r"$\alpha$", r"$\mu$", r"$\sigma$"]
    assert [cells[(1, j)] for j in range(1, 6)] == ["624", "0.265", "0.432", "0.511", "73.6"]
    assert [cells[(2, j)] for j in range(1, 6)] == ["624", "0.001", "0.001", "0.008", "5.1"]
    assert [cells[(3, j)] for j in range(1, 6)] == ["624", "0.035", "0.042", "—", "859.3"]
    assert len(cells) == 4 * 6
    texts = [t.get_text() for t in fig.texts]
    assert any("2 series excluded: eta1 outside (0,1)" in t for t in texts)
    assert any(t.startswith("Table 1") for t in texts)


def test_render_table_table3_units_row_and_custom_names():
    df = pd.DataFrame(
        [[80, 0.5, 1.1], ["km/h", "m/s²", "s"]],
        columns=["v_max", "a", "speed"],
        index=["value", "unit"],
    )
    fig = P.render_table(
        df,
        "Table 3 — Parameter values",
        float_format="{:g}",
        columns={"speed": "my speed"},
        rows={"value": "Value (calibrated)"},
        index_header="Parameter",
    )
    cells = table_texts(fig)
    assert [cells[(0, j)] for j in range(4)] == ["Parameter", r"$v_{\max}$", r"$a$", "my speed"]
    assert [cells[(1, j)] for j in range(4)] == ["Value (calibrated)", "80", "0.5", "1.1"]
    assert [cells[(2, j)] for j in range(4)] == ["Unit", "km/h", "m/s²", "s"]


def test_render_table_rejects_empty_and_untitled():
    with pytest.raises(WavetimeInputError, match="shape"):
        P.render_table(pd.DataFrame(), "Table 1")
    with pytest.raises(WavetimeInputError, match="title"):
        P.render_table(pd.DataFrame({"a": [1]}), "  ")


# ------------------------------------------------------------------------------------------
# per-figure content
# ------------------------------------------------------------------------------------------


def test_fig03_colours_segments_by_mean_speed_and_one_panel_per_run():
    traj = traj_df(n_veh=2, n_t=4)
    fig = P.fig03_spatiotemporal(traj, "one run")
    (ax,) = data_axes(fig)
    (lc,) = [c for c in ax.collections if isinstance(c, LineCollection)]
    v = traj["speed_mps"].to_numpy().reshape(2, 4)
    np.testing.assert_allclose(lc.get_array(), np.concatenate([(r[:-1] + r[1:]) / 2 for r in v]))
    assert len(lc.get_segments()) == 2 * 3
    assert ax.get_xlabel() == "time (s)" and ax.get_ylabel() == "position (m)"
    multi = pd.concat(
        [traj_df(run="p50"), traj_df(run="p40"), traj_df(run="p30")], ignore_index=True
    )
    fig = P.fig03_spatiotemporal(multi, "three runs")
    assert [a.get_title() for a in data_axes(fig)] == ["(a) run p50", "(b) run p40", "(c) run p30"]
    assert len(colorbar_axes(fig)) == 1


def test_fig_tau_tilde_pairs_twin_axes_and_stds_in_title():
    fig = P.fig_tau_tilde_pairs([tau_panel()], "Fig. 6 — constant τ̃ pairs")
    ax, ax2 = data_axes(fig)
    assert ax.get_ylabel() == r"$\tilde{\tau}_n(t)$ (s)" and ax2.get_ylabel() == "speed (m/s)"
    assert "1.96 m/s" in ax.get_title() and "0.59 s" in ax.get_title()
    assert ax.get_title().startswith("(a) run p101, follower 2")
    np.testing.assert_allclose(ax.lines[0].get_ydata(), 1.2 + 0.1 * np.sin(T))


def test_fig07_ylabel_and_data():
    xis = [np.sin(T), 2.0 * np.cos(T), 0.5 - T / 10]  # distinct, so a panel mix-up shows
    panels = [dict(label=f"({c}) x", time_s=T, xi=x) for c, x in zip("abc", xis, strict=True)]
    fig = P.fig07_xi(panels, "three")
    axes = data_axes(fig)
    assert len(axes) == 3
    assert all(a.get_ylabel() == r"$\xi_n(t)$ (s/s)" for a in axes)
    assert [a.get_title() for a in axes] == ["(a) x", "(b) x", "(c) x"]
    for ax, xi in zip(axes, xis, strict=True):
        zero, line = ax.lines  # the zero line xi oscillates around, then the series
        assert list(zero.get_ydata()) == [0.0, 0.0]
        np.testing.assert_array_equal(line.get_xdata(), T)
        np.testing.assert_array_equal(line.get_ydata(), xi)


def test_fig08_relocates_whole_platoon_to_start_at_zero():
    traj = traj_df(n_veh=3)
    tau = pd.DataFrame({"time_s": T, "follower": 2, "tau_tilde_s": 1.0 + 0 * T})
    fig = P.fig08_oscillation(traj, tau, "interval")
    ax_a = data_axes(fig)[0]
    starts = [ln.get_ydata()[0] for ln in ax_a.lines]
    first = traj[traj["time_s"] == 0].sort_values("vehicle")["position_m"].to_numpy()
    # rear car (vehicle 3) starts at 0 m; spacings kept
    np.testing.assert_allclose(starts, first - first.min())
    assert min(starts) == 0.0 and np.ptp(starts) > 0


def test_fig08_segments_drawn_separately_and_one_run_only():
    tau = pd.DataFrame(
        {
            "time_s": np.r_[T[:5], T[10:15]],
            "follower": 2,
            "segment": np.repeat([0, 1], 5),
            "tau_tilde_s": np.r_[np.ones(5), 2 * np.ones(5)],
        }
    )
    fig = P.fig08_oscillation(traj_df(n_veh=2), tau, "interval")
    ax_t = data_axes(fig)[2]
    assert [len(ln.get_xdata()) for ln in ax_t.lines] == [5, 5]
    assert [t.get_text() for t in ax_t.get_legend().get_texts()] == ["follower 2"]
    two_runs = pd.concat([traj_df(run="a"), traj_df(run="b")], ignore_index=True)
    with pytest.raises(WavetimeInputError, match="'traj' column 'run'"):
        P.fig08_oscillation(two_runs, tau, "interval")


def test_fig09_markers_and_line():
    fig = P.fig09_sqrt_n([2, 0, 1], [0.5, 0.0, 0.3], [0.42, 0.0, 0.3], "x")
    (ax,) = data_axes(fig)
    line, marks = ax.lines
    np.testing.assert_allclose(line.get_xdata(), [0, 1, 2])  # sorted by car number
    np.testing.assert_allclose(marks.get_ydata(), [0.0, 0.3, 0.5])
    assert marks.get_linestyle() == "None"


def test_fig10_three_rows_per_case():
    fig = P.fig10_platoon([fig10_panel(), fig10_panel("b"), fig10_panel("c")], "x")
    titles = [a.get_title() for a in data_axes(fig)]
    assert (
        titles[0].startswith("(a1)")
        and titles[3].startswith("(a2)")
        and titles[8].startswith("(c3)")
    )
    with pytest.raises(WavetimeInputError, match="length_emp_m"):
        bad = fig10_panel()
        del bad["length_emp_m"]
        P.fig10_platoon([bad], "x")


def test_fig11_shared_fixed_colour_scale_and_layouts():
    four = P.fig11_bottleneck([bottleneck_panel(c) for c in "abcd"], "x")
    axes = data_axes(four)
    assert len(axes) == 4
    (cax,) = colorbar_axes(four)
    assert cax._colorbar.mappable.norm.vmin == 0 and cax._colorbar.mappable.norm.vmax == 25
    assert cax.get_ylabel() == "speed (m/s)"
    sc = [c for c in axes[0].collections if isinstance(c, PathCollection)][0]
    assert sc.norm.vmax == 25
    p = bottleneck_panel("(c) from a DataFrame")
    df = pd.DataFrame({k: p[k] for k in ("time_s", "position_m", "speed_mps")})
    two = P.fig11_bottleneck([{"label": "(c) sim", "traj": df}, bottleneck_panel("(d)")], "x")
    assert len(data_axes(two)) == 2
    with pytest.raises(WavetimeInputError, match="panels"):
        P.fig11_bottleneck([bottleneck_panel(c) for c in "abcde"], "x")


def test_fig11_thins_dense_panels_deterministically():
    p = bottleneck_panel("(c) sim")  # 20 points
    fig = P.fig11_bottleneck([p], "x", max_points_per_panel=6)  # every ceil(20/6) = 4th point
    (sc,) = [c for c in data_axes(fig)[0].collections if isinstance(c, PathCollection)]
    np.testing.assert_allclose(sc.get_offsets()[:, 0], p["time_s"][::4])
    np.testing.assert_allclose(sc.get_array(), p["speed_mps"][::4])
    fig = P.fig11_bottleneck([p], "x", max_points_per_panel=None)
    (sc,) = [c for c in data_axes(fig)[0].collections if isinstance(c, PathCollection)]
    assert len(sc.get_offsets()) == 20


def test_fig12_statistics_table_computed_and_given():
    a = np.array([0.01, 0.02, 0.03, 0.04, np.nan])
    fig = P.fig12_armpse(a, None, "x")
    cells = table_texts(fig)
    got = {cells[(i, 0)]: cells[(i, 1)] for i in range(1, 7)}
    assert got == {
        "mean": "0.0250",
        "median": "0.0250",
        "std": f"{np.std(a[:4], ddof=1):.4f}",
        "min": "0.0100",
        "max": "0.0400",
        "n": "4",
    }
    given = pd.DataFrame({"statistic": ["mean", "n"], "value": [0.5, 7]})
    cells = table_texts(P.fig12_armpse(a, given, "x"))
    assert {cells[(1, 0)]: cells[(1, 1)], cells[(2, 0)]: cells[(2, 1)]} == {
        "mean": "0.5000",
        "n": "7",
    }
    (ax_h,) = data_axes(fig)
    assert sum(p.get_height() for p in ax_h.patches) == 4


def test_fig13_paper_colours():
    fig = P.fig13_trajectory([fig13_panel()], "x")
    ax = data_axes(fig)[0]
    colours = [to_hex(ln.get_color()) for ln in ax.lines]
    assert colours == [P.OKABE_ITO["blue"].lower(), P.OKABE_ITO["vermillion"].lower()]
    (band,) = [c for c in ax.collections if isinstance(c, PolyCollection)]
    r, g, b, _ = band.get_facecolor()[0]
    assert r == g == b  # grey
    assert [a.get_ylabel() for a in data_axes(fig)] == ["spacing (m)", "speed (m/s)"]


def test_fig14_alpha_sigma_in_panel_title():
    fig = P.fig14_ssa(T, T, T, T, T, T, 0.71, 0.022, "x")
    titles = [a.get_title() for a in data_axes(fig)]
    assert any("0.71" in t and "0.022" in t and t.startswith("(c)") for t in titles)


def test_landscape_marks_optimum_and_checks_shape():
    tg, wg = np.array([0.5, 1.0, 1.5]), np.array([3.0, 4.0])
    r = np.array([[0.1, 0.2], [0.01, 0.05], [0.0, np.nan]])
    fig = P.rmspe_landscape_plot(tg, wg, r, (1.0, 3.0, 0.01), "x")
    ax = data_axes(fig)[0]
    assert (ax.lines[-1].get_xdata()[0], ax.lines[-1].get_ydata()[0]) == (1.0, 3.0)
    mesh = ax.collections[0].get_array()
    assert np.ma.count_masked(mesh) == 2 or np.isnan(np.asarray(mesh, float)).sum() == 2
    with pytest.raises(WavetimeInputError, match="shape"):
        P.rmspe_landscape_plot(tg, wg, r.T, (1.0, 3.0), "x")


def test_sensitivity_panel_order_and_units():
    df = pd.DataFrame(
        [(s, p, s) for s in (0.9, 1.0) for p in ("sigma", "mu", "alpha")],
        columns=["w_scale", "parameter", "median"],
    )
    axes = data_axes(P.sensitivity_plot(df, "x"))
    assert [a.get_ylabel() for a in axes] == [
        r"median $\alpha$ (1/s)",
        r"median $\mu$ (s/s)",
        r"median $\sigma$ (s$^{-1/2}$)",
    ]


# ------------------------------------------------------------------------------------------
# bad input
# ------------------------------------------------------------------------------------------


def test_bad_input_messages_name_the_problem():
    with pytest.raises(WavetimeInputError, match="column 'speed_mps'.*missing"):
        P.fig03_spatiotemporal(traj_df().drop(columns="speed_mps"), "x")
    with pytest.raises(WavetimeInputError, match="array lengths"):
        P.fig09_sqrt_n([0, 1, 2], [0, 1], [0, 1, 2], "x")
    with pytest.raises(WavetimeInputError, match="panel 0 key 'tau_tilde_std_s'"):
        p = tau_panel()
        del p["tau_tilde_std_s"]
        P.fig_tau_tilde_pairs([p], "Fig. 4")
    with pytest.raises(WavetimeInputError, match="title"):
        P.fig07_xi([dict(label="a", time_s=T, xi=T)], "")
    with pytest.raises(WavetimeInputError, match="1-D"):
        P.fig14_ssa(np.ones((2, 2)), T, T, T, T, T, 1, 1, "x")

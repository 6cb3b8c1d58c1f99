"""Every stage runs or says why, on a user's data: unit tests of the pieces the default
target relies on (Figs. 4-7 windows where τ̃ is defined, the platoon calibration of a set
whose runs cannot be used, Fig. 10's titles). The DAG tests are in test_user_data_dag.py."""

from __future__ import annotations

import numpy as np
import pandas as pd

from wavetime.pipeline.figures import pair_windows


def _pair(duration_s: float, undefined_s: float):
    t = np.round(np.arange(int(round(duration_s * 10)) + 1) * 0.1, 9)
    v = 10.0 + np.sin(0.3 * t)
    canon = pd.DataFrame(
        {
            "run": "r",
            "vehicle": np.repeat([1, 2], t.size),
            "time_s": np.tile(t, 2),
            "position_m": np.r_[10.0 * t + 30.0, 10.0 * t],
            "speed_mps": np.tile(v, 2),
        }
    )
    tau = np.where(t < undefined_s - 1e-9, np.nan, 1.5 + 0.01 * np.sin(t))
    wtt = pd.DataFrame(
        {"follower": 2, "segment": 0, "time_s": t, "tau_tilde_s": tau, "xi": np.gradient(tau)}
    )
    return canon, wtt


def test_an_84_s_pair_whose_tau_is_undefined_at_first_has_its_60_s_window():
    canon, wtt = _pair(84.0, undefined_s=2.3)
    w = pair_windows(canon, wtt, dataset="d", window_s=60.0)
    assert len(w) == 1
    assert w["t_start_s"].iloc[0] == 2.3 and w["t_end_s"].iloc[0] == 62.3


def test_windows_restart_after_an_interior_stretch_of_undefined_tau():
    canon, wtt = _pair(150.0, undefined_s=0.0)
    tau = wtt["tau_tilde_s"].to_numpy().copy()
    tau[(wtt.time_s > 50.0) & (wtt.time_s < 55.0)] = np.nan
    w = pair_windows(canon, wtt.assign(tau_tilde_s=tau), dataset="d", window_s=40.0)
    starts = w["t_start_s"].round(6).tolist()
    assert starts[0] == 0.0 and 55.0 in starts  # a window starts where τ̃ is defined again
    for a, b in zip(w.t_start_s, w.t_end_s, strict=True):
        m = (wtt.time_s >= a) & (wtt.time_s < b)
        assert np.isfinite(tau[m.to_numpy()]).all()


def _fig10_panels(k: int, run: str):
    t = np.round(np.arange(200) * 0.1, 9)
    traj = pd.DataFrame(
        {
            "run": "x",
            "vehicle": np.repeat([1, 2, 3], t.size),
            "time_s": np.tile(t, 3),
            "position_m": np.r_[10 * t + 40, 10 * t + 20, 10 * t],
            "speed_mps": np.full(3 * t.size, 10.0),
        }
    )
    return [
        {
            "label": f"peachtree {run}{j}",
            "vehicle": np.array([1, 2, 3]),
            "std_sim_mps": np.array([0.5, 0.6, 0.7]),
            "std_emp_mps": np.array([0.5, 0.55, 0.75]),
            "time_s": t,
            "length_sim_m": np.full(t.size, 40.0),
            "length_emp_m": np.full(t.size, 40.0),
            "traj": traj,
        }
        for j in range(k)
    ]


def test_fig10_panel_titles_do_not_overlap():
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    from wavetime.plots import fig10_platoon

    for k in (3, 4):
        fig = fig10_platoon(
            _fig10_panels(k, "peachtree_export_p1_f1234_l1230_t5678_"), "Fig. 10 — test"
        )
        canvas = FigureCanvasAgg(fig)
        canvas.draw()
        renderer = canvas.get_renderer()
        axes = np.array(fig.axes[: 3 * k]).reshape(3, k)
        for row in range(3):
            boxes = [axes[row, j].title.get_window_extent(renderer) for j in range(k)]
            for a, b in zip(boxes[:-1], boxes[1:], strict=True):
                assert a.x1 < b.x0, (k, row, a, b)  # each title ends before the next starts


def test_per_file_vehicles_and_the_new_reader_keys_reach_the_reader():
    """datasets.X.vehicles_by_run picks one file's vehicles (over vehicles:), carried per run
    into a batch's reader parameters; the reader keys of issue 18 reach ReaderLimits and the
    options."""
    import copy
    from pathlib import Path

    import yaml

    from wavetime.io import ReaderLimits
    from wavetime.pipeline.batch import reader_of
    from wavetime.workflow import Settings, to_params

    repo = Path(__file__).resolve().parents[1]
    cfg = copy.deepcopy(yaml.safe_load((repo / "config/config.yaml").read_text()))
    cfg["datasets"]["vicolungo"]["vehicles_by_run"] = {"JRC-VC_280219_part2": [1, 2, 3]}
    cfg["datasets"]["vicolungo"]["reader"] = {"split_at_gaps": True, "stationary_speed_mps": 0.0}
    cfg["reader"]["negative_speed_tol_mps"] = 0.2
    s = Settings.from_config(cfg)
    one = to_params(s.read_settings("vicolungo", "JRC-VC_280219_part2"))
    other = to_params(s.read_settings("vicolungo", "JRC-VC_280219_part3"))
    assert one["options"]["vehicles"] == [1, 2, 3] and "vehicles" not in other["options"]
    assert one["options"]["split_at_gaps"] is True
    limits = ReaderLimits(**one["limits"])
    assert limits.negative_speed_tol_mps == 0.2 and limits.stationary_speed_mps == 0.0
    batch = {"base": to_params(s.read_settings("vicolungo", None)), "windows": {}}
    batch["vehicles"] = {"JRC-VC_280219_part2": [1, 2, 3]}
    assert reader_of(batch, "JRC-VC_280219_part2")["options"]["vehicles"] == [1, 2, 3]
    assert "vehicles" not in reader_of(batch, "JRC-VC_280219_part3")["options"]

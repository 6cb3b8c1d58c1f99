"""Rule figs_tau_tilde_pairs: Figs. 4-7 — pairs picked by the paper's criteria (section 3.2)."""

import sys

from wavetime.errors import user_errors
from wavetime.meta import save_png, write_parquet
from wavetime.pipeline import (
    figure_windows,
    no_window_note,
    panels_from_series,
    select_figure_windows,
    window_series,
)
from wavetime.pipeline.batch import read_pair_tables
from wavetime.plots import fig07_xi, fig_tau_tilde_pairs

TITLES = {
    "fig04": "Fig. 4 — τ̃, vₙ and vₙ₋₁ where the leader's speed fluctuates strongly",
    "fig05": "Fig. 5 — τ̃, vₙ and vₙ₋₁ where the leader's speed is nearly constant",
    "fig06": "Fig. 6 — strongly fluctuating leader, nearly constant τ̃",
    "fig07": "Fig. 7 — time series of ξₙ(t)",
}

with user_errors(snakemake.log[0]):
    p = snakemake.params
    keys = [tuple(k) for k in p.pairs]
    canon, wtt = read_pair_tables(
        snakemake.input.canon, p.canon_counts, snakemake.input.wtt, p.wtt_counts
    )
    windows = figure_windows(canon, wtt, keys, p.window_s)
    note = None
    if windows.empty:  # every pair shorter than a window, or excluded: say so, in the figures
        note = no_window_note([k[0] for k in keys], p.window_s)
        print(f"wavetime: note: Figs. 4-7: {note}", file=sys.stderr)
    # the figures' parameters (not how the inputs were cut into files)
    hashed = {"pairs": p.pairs, "window_s": p.window_s}
    write_parquet(windows, snakemake.output.windows, params=hashed)
    picks = select_figure_windows(windows)
    for fig, png, pq in zip(
        ["fig04", "fig05", "fig06", "fig07"],
        snakemake.output.png,
        snakemake.output.parquet,
        strict=True,
    ):
        series = window_series(picks[fig], canon, wtt)
        write_parquet(series, pq, params=hashed)
        panels = panels_from_series(series)
        plot = fig07_xi if fig == "fig07" else fig_tau_tilde_pairs
        save_png(plot(panels, TITLES[fig], note=note), png)

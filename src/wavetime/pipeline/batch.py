"""The per-run spine steps applied to a batch of runs in one process (``docs/DESIGN.md``,
"Batching").

The per-run steps of the spine (ingest, Newell calibration, wave travel time, ADF/Vasicek,
the robust OU fit) run as one job per *batch* of runs rather than five jobs per run, so
Python start-up and imports are paid once per batch, and each run's tables pass from step
to step in memory (each is written once, never read back). A batch job writes the same
per-run files, with the same bytes, as one job per run would: every file's provenance
(``config_hash`` of the step's own parameters, the carried input rejections, units)
depends only on its run, never on the batch it was computed in, so outputs are identical
whatever the batch size and core count.

:func:`batches_of` cuts a data set's sorted runs into consecutive batches; :func:`run_batch`
runs steps 1-5 over a batch (the pipeline functions of :mod:`wavetime.pipeline`);
:func:`split_tracks` is the ingest of a track file (NGSIM, highD): the file is read once
and every kept leader-follower piece written as its own canonical run.
"""

from __future__ import annotations

import sys
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import pandas as pd

from ..errors import WavetimeInputError

__all__ = [
    "OUTPUTS",
    "batches_of",
    "ingest_batch",
    "reader_of",
    "run_batch",
    "split_tracks",
    "track_runs",
]

#: the per-run outputs of a batch (name -> folder under ``{results}/{dataset}``)
OUTPUTS: dict[str, str] = {
    "canonical": "canonical",
    "newell": "newell",
    "wtt": "wave_travel_time",
    "stats": "stats",
    "robust": "ou_robust",
    "by_interval": "ou_by_interval",
    "adequacy": "adequacy",
}

CANONICAL_UNITS = {"time_s": "s", "position_m": "m", "speed_mps": "m/s"}
NEWELL_UNITS = {
    "tau_s": "s",
    "w_mps": "m/s",
    "delta_m": "m",
    "rmspe": "eq. 6 as printed",
    "w_low_mps": "m/s, 95 % profile-likelihood interval of w",
    "w_high_mps": "m/s",
    "m_eff": "effective number of independent spacing errors",
}
WTT_UNITS = {"time_s": "s", "tau_tilde_s": "s", "xi": "s/s"}
ROBUST_UNITS = {"alpha": "1/s", "sigma": "1/sqrt(s)", "noise_s": "s", "dt_s": "s", "w_mps": "m/s"}


def batches_of(runs: Sequence[str], size: int) -> list[list[str]]:
    """Consecutive batches of ``size`` runs of the sorted ``runs`` (the last may be short).

    Adding or removing a run changes the inputs of its batch and of the batches after it in
    sort order, so those (and only those) rerun.
    """
    if int(size) < 1:
        raise ValueError(f"batch size must be >= 1, got {size!r}")
    ordered = sorted(runs)
    n = int(size)
    return [ordered[k : k + n] for k in range(0, len(ordered), n)]


def _ingest(raw: str, dest: str, reader: Mapping[str, Any]) -> tuple[pd.DataFrame, list[str]]:
    from ..io import ReaderLimits, read_or_reject
    from ..meta import write_parquet

    df, rejected = read_or_reject(
        raw,
        reader["format"],
        ReaderLimits(**reader["limits"]),
        reader["on_bad_input"],
        **reader["options"],
    )
    if rejected:
        print(
            f"wavetime: warning: run excluded (reader.on_bad_input: exclude): {rejected}",
            file=sys.__stderr__,
        )
    extra: dict[str, Any] = {"source": str(raw), "rejected": rejected, "units": CANONICAL_UNITS}
    if df.attrs.get("split"):
        # cut at position jumps or leader changes: the pieces and the one kept
        extra["split"] = df.attrs["split"]
    write_parquet(df, dest, params=reader, extra=extra)
    return df, [rejected] if rejected else []


def _chain(
    run: str,
    canon: pd.DataFrame,
    rejected: list[str],
    out: Mapping[str, str],
    p: Mapping[str, Mapping[str, Any]],
    dataset: str,
) -> None:
    """Steps 2-5 of one run, each table passed on in memory and written once."""
    from ..meta import write_parquet
    from .robust import adequacy_run, by_interval_run, robust_run
    from .spine import calibrate_run, stationarity_run, wave_travel_time_run

    rej = {"rejected": rejected}
    q = dict(p["newell"]["newell"]) | dict(p["newell"]["identification"])
    newell = calibrate_run(canon, dataset=dataset, **q)
    write_parquet(newell, out["newell"], params=q, extra=rej | {"units": NEWELL_UNITS})

    w = p["wave_travel_time"]
    wtt = wave_travel_time_run(
        canon,
        newell,
        dt_s=w["dt_s"],
        segments=w["segments"],
        segment_params=dict(w["segment_params"]),
    )
    write_parquet(wtt, out["wtt"], params=dict(w), extra=rej | {"units": WTT_UNITS})

    s = p["stationarity"]
    stats = stationarity_run(wtt, run=run, dt_s=s["dt_s"], adf=dict(s["adf"]))
    write_parquet(stats, out["stats"], params=dict(s), extra=rej)

    r = p["ou_robust"]
    rob = r["robust"]
    robust = robust_run(
        wtt,
        canon,
        newell,
        run=run,
        dt_s=r["dt_s"],
        step_s=rob["step_s"],
        min_obs=rob["min_obs"],
        smoothing_s=rob.get("smoothing_s", "auto"),
        segments=r["segments"],
        segment_params=dict(r["segment_params"]),
    )
    write_parquet(robust, out["robust"], params=dict(r), extra=rej | {"units": ROBUST_UNITS})
    intervals = by_interval_run(wtt, run=run, dt_s=r["dt_s"], intervals_s=rob["intervals_s"])
    write_parquet(intervals, out["by_interval"], params=dict(r), extra=rej)
    adequacy = adequacy_run(
        wtt, run=run, dt_s=r["dt_s"], lags=rob["ljung_box_lags"], regression=r["regression"]
    )
    write_parquet(adequacy, out["adequacy"], params=dict(r), extra=rej)


def run_batch(
    runs: Sequence[str],
    inputs: Mapping[str, Sequence[str]],
    outputs: Mapping[str, Sequence[str]],
    params: Mapping[str, Any],
    *,
    dataset: str,
    on_bad_input: str = "stop",
) -> None:
    """Run steps 1-5 of the spine over a batch of runs, writing every run's outputs.

    Parameters
    ----------
    runs
        The batch's runs, in order.
    inputs
        ``{"raw": [raw file per run]}`` (the batch ingests them), lists aligned with
        ``runs``, or ``{"bundle": [path]}``: the batch's canonical tables in one file, written
        by :func:`split_tracks` beside the per-run ones (one input instead of one per run:
        Snakemake checksums every input of a job once per output, so per-run inputs cost
        ``7 B^2`` checksums per batch of ``B`` runs).
    outputs
        ``{name: [path per run]}`` for every name of :data:`OUTPUTS` (``canonical`` only
        with ``raw`` inputs).
    params
        Each step's parameters, exactly those a job of one run would hash into its outputs'
        ``config_hash``: ``reader`` (``{"base": ..., "windows": ...}``, :func:`reader_of`),
        ``newell``
        (``{"newell": ..., "identification": ...}``), ``wave_travel_time``,
        ``stationarity``, ``ou_robust``.
    dataset
        The data set (it enters the GA seeds, :func:`wavetime.meta.derive_seed`).
    on_bad_input
        ``reader.on_bad_input`` of the data set. A :class:`~wavetime.errors.WavetimeInputError`
        raised by steps 2-5 of a run is re-raised naming the run's input file (``stop``), or
        the run is left out like a rejected one: its outputs are empty and carry the message
        in their ``rejected`` metadata, so the gathers and tables count it (``exclude``).
    """
    from ..meta import rejections

    bundle = _read_bundle(inputs["bundle"][0]) if "bundle" in inputs else {}
    for k, run in enumerate(runs):
        out = {name: str(paths[k]) for name, paths in outputs.items()}
        if "raw" in inputs:
            reader = reader_of(params["reader"], run)
            canon, rejected = _ingest(str(inputs["raw"][k]), out["canonical"], reader)
        elif "canonical" in inputs:
            path = str(inputs["canonical"][k])
            canon, rejected = pd.read_parquet(path), rejections(path)
        else:
            canon, rejected = bundle[run], []
        source = _source_of(run, inputs, k)
        try:
            _chain(run, canon, rejected, out, params, dataset)
        except WavetimeInputError as exc:
            # bad input found after ingest (steps 2-5): the house policy applies here too, and
            # the message always names the input file
            msg = str(exc) if source in str(exc) else f"{source}: {exc}"
            if on_bad_input != "exclude":
                raise WavetimeInputError(msg) from None
            print(
                f"wavetime: warning: run excluded (reader.on_bad_input: exclude): {msg}",
                file=sys.__stderr__,
            )
            _chain(run, canon.iloc[:0], [*rejected, msg], out, params, dataset)


def _source_of(run: str, inputs: Mapping[str, Sequence[str]], k: int) -> str:
    """The raw file behind a run of the batch (its canonical table's ``source`` metadata)."""
    from ..meta import read_metadata

    if "raw" in inputs:
        return str(inputs["raw"][k])
    if "canonical" in inputs:
        return str(
            read_metadata(str(inputs["canonical"][k])).get("source") or inputs["canonical"][k]
        )
    return f"{inputs['bundle'][0]} (run {run})"


def ingest_batch(
    runs: Sequence[str], raws: Sequence[str], dests: Sequence[str], reader: Mapping[str, Any]
) -> None:
    """Step 1 of a batch of run files: each read (:func:`wavetime.io.read_or_reject`) and
    written as its canonical table, with the metadata a job of one run wrote.

    Under ``on_bad_input: stop`` every file of the batch is read before the job stops, so each
    bad file of the batch gets its one-line message (``wavetime: error: …``).
    """
    errors = []
    for run, raw, dest in zip(runs, raws, dests, strict=True):
        try:
            _ingest(str(raw), str(dest), reader_of(reader, run))
        except WavetimeInputError as exc:  # on_bad_input: stop - read the rest, then stop
            errors.append(str(exc))
    if errors:
        # one line per bad file, each in the house format (user_errors prefixes the first);
        # the job fails, so Snakemake removes the batch's outputs: nothing partial is left
        raise WavetimeInputError("\nwavetime: error: ".join(errors))


def reader_of(reader: Mapping[str, Any], run: str) -> dict[str, Any]:
    """One run's reader parameters from a batch's ``{"base": ..., "windows": {run: [a, b]}}``
    (the data set's reader parameters, and the OpenACC time windows of the runs that have
    one): exactly the dict the workflow's ``reader_params(dataset, run)`` gives."""
    out = dict(reader["base"])
    window = reader.get("windows", {}).get(run)
    if window is not None:
        out["options"] = dict(out["options"]) | {"time_window_s": window}
    return out


def _read_bundle(path: str) -> dict[str, pd.DataFrame]:
    """``{run: canonical table}`` of a batch bundle written by :func:`split_tracks`, each
    table as :meth:`wavetime.io.TrackPieces.run_table` gives it."""
    import pyarrow.parquet as pq

    table = pq.read_table(path).to_pandas()
    out = {}
    for run, g in table.groupby("run", sort=False, observed=True):
        df = g.reset_index(drop=True)
        df["run"] = pd.Series([str(run)] * len(df), dtype=str)
        out[str(run)] = df
    return out


def _read_tracks(path: str | Path, fmt: str, limits: Any) -> pd.DataFrame:
    from ..io import read_highd, read_ngsim_tracks

    if fmt == "ngsim":
        return read_ngsim_tracks(path, limits=limits)
    if fmt == "highd":
        return read_highd(path, dt_s=limits.dt_s, limits=limits)
    raise ValueError(f"not a track format: {fmt!r}")


def track_runs(path: str | Path, fmt: str, limits: Mapping[str, Any]) -> tuple[list[str], dict]:
    """The runs (kept leader-follower pieces) of one track file and the pairing summary.

    Parameters
    ----------
    path
        An NGSIM file or a highD ``*_tracks.csv``.
    fmt
        ``"ngsim"`` or ``"highd"``.
    limits
        :class:`wavetime.io.ReaderLimits` fields (``min_duration_s`` drops short pieces).
    """
    from ..io import ReaderLimits, pairs_from_tracks

    lim = ReaderLimits(**limits)
    pieces = pairs_from_tracks(_read_tracks(path, fmt, lim), source=path, limits=lim)
    kept = pieces.pieces.loc[pieces.pieces["kept"], "run"]
    return sorted(str(r) for r in kept), dict(pieces.summary)


def split_tracks(
    path: str | Path,
    runs: Sequence[str],
    outputs: Sequence[str],
    reader: Mapping[str, Any],
    bundles: Mapping[str, Sequence[str]] | None = None,
) -> dict[str, int]:
    """Ingest of a track file: read it once, write every kept pair piece as a canonical run.

    Parameters
    ----------
    path
        The NGSIM file or highD ``*_tracks.csv``.
    runs, outputs
        The runs the DAG expects (:func:`track_runs` at DAG-build time) and their canonical
        paths, aligned. A file whose pieces differ from ``runs`` is an error (the DAG is
        stale: the file changed after its pieces were listed).
    reader
        The reader parameters (``format, limits, options, on_bad_input``) as for one run;
        they are each output's ``config_hash``.
    bundles
        ``{bundle path: [runs]}``: also write each batch's canonical tables in one file (the
        spine batch's single input, :func:`run_batch`).

    Returns
    -------
    dict
        The pairing summary (pieces, kept, dropped short, ended by reason).
    """
    from ..errors import WavetimeInputError
    from ..io import ReaderLimits, pairs_from_tracks
    from ..meta import write_parquet

    lim = ReaderLimits(**reader["limits"])
    pieces = pairs_from_tracks(_read_tracks(path, reader["format"], lim), source=path, limits=lim)
    have = sorted(str(r) for r in pieces.pieces.loc[pieces.pieces["kept"], "run"])
    if have != sorted(runs):
        raise WavetimeInputError(
            f"{path}: found {len(have)} leader-follower pieces, the workflow expected "
            f"{len(runs)}; expected the file unchanged since its pieces were listed "
            "(rerun Snakemake to list them again)"
        )
    summary = dict(pieces.summary)
    extra = {"source": str(path), "rejected": None, "units": CANONICAL_UNITS, "pairing": summary}
    for run, dest in zip(runs, outputs, strict=True):
        write_parquet(pieces.run_table(run), dest, params=reader, extra=extra)
    for dest, members in (bundles or {}).items():
        parts = [pieces.run_table(r) for r in members]
        write_parquet(pd.concat(parts, ignore_index=True), dest, params=reader, extra=extra)
    return summary

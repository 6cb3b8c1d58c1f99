"""The per-run steps of the analysis applied to a batch of runs in one process
(``docs/DESIGN.md``, "Batching").

The per-run steps (ingest, Newell calibration, wave travel time, ADF/Vasicek, the robust OU
fit, the Δt diagnostic, the adequacy tests) run as one job per step and *batch* of runs
rather than one job per step and run, so Python start-up and imports are paid once per step
and batch, and each job's ``params`` are exactly its step's settings
(:data:`wavetime.workflow.steps.BATCH_STEPS`). Step 1 writes each run's canonical table
(``canonical/{run}.parquet``); each later step one *batch table* per batch
(``batches/{step}/{k}.parquet``, :mod:`wavetime.pipeline.batch_tables`), which the next
steps read, so the DAG of 10⁵ pairs holds 10⁵ + 6 x (number of batches) paths rather than
7 x 10⁵. The provenance of every table (``config_hash`` of the step's own settings, the
carried input rejections, units) depends only on its runs, never on the batch they were
computed in, so the gathered tables (and everything after them) are the same bytes whatever
the batch size and core count.

:func:`run_step` runs one step over a batch (:data:`RUN_STEPS`: the pipeline function of
each); :func:`ingest_batch` is step 1 of a batch of run files; :func:`split_file` is the
ingest of a file of many runs (a track file, NGSIM or highD, or a run file whose pieces are
kept, ``keep_pieces: all``): the file is read once and every kept piece written as its own
canonical run, and each batch's pieces as one bundle; :func:`read_canonical` reads
canonical tables from either.
"""

from __future__ import annotations

import sys
from collections.abc import Callable, Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any

import pandas as pd

from ..errors import Reason, WavetimeInputError, carried_message, reason_of
from ..meta import read_metadata, rejections, write_parquet
from ..results import (
    CANONICAL_TABLE,
    NEWELL_TABLE,
    ROBUST_TABLE,
    TAU_MODELS_TABLE,
    WTT_TABLE,
    units,
)
from ..workflow.batching import batches_of
from ..workflow.discovery import TRACK_FORMATS, run_name
from ..workflow.settings import from_params, to_params
from ..workflow.steps import (
    BATCH_STEPS,
    AdequacyStep,
    AdfVasicekStep,
    NewellStep,
    OuByIntervalStep,
    OuRobustStep,
    TauModelsStep,
    TauModelsStepsStep,
    WaveTravelTimeStep,
)
from .batch_tables import (
    by_dataset,
    iter_batches,
    read_batch_runs,
    write_batch_table,
)

__all__ = [
    "batches_of",
    "ingest_batch",
    "reader_of",
    "ingest_records",
    "is_bundle",
    "iter_canonical",
    "read_pair_tables",
    "read_canonical",
    "RUN_STEPS",
    "run_step",
    "split_file",
    "file_runs",
]

# The readers (wavetime.io: scipy, the format parsers) are imported inside the ingest
# functions, and each step's science inside its function (RUN_STEPS): a job imports only what
# its step needs, and job start-up is paid once per step and batch.

CANONICAL_UNITS = units(CANONICAL_TABLE)
NEWELL_UNITS = units(NEWELL_TABLE)
WTT_UNITS = units(WTT_TABLE)
ROBUST_UNITS = units(ROBUST_TABLE)


def _read_with(path: str | Path, reader: Mapping[str, Any]) -> tuple[pd.DataFrame, str | None]:
    """:func:`wavetime.io.read_or_reject` of a run file with its reader parameters
    (``format, limits, options, on_bad_input``: ``Settings.read_settings``,
    :mod:`wavetime.workflow.settings`)."""
    # lazy: the readers (~0.4 s), ingest jobs only
    from ..io import ReaderLimits, read_or_reject

    return read_or_reject(
        path,
        reader["format"],
        ReaderLimits(**reader["limits"]),
        reader["on_bad_input"],
        **reader["options"],
    )


def _warn_excluded(message: str) -> None:
    """The one warning line of a run left out under ``reader.on_bad_input: exclude`` (or,
    under either policy, a stationary run: a note, not a fault)."""
    why = (
        "stationary pair, reader.stationary_speed_mps"
        if reason_of(message) is Reason.STATIONARY
        else "reader.on_bad_input: exclude"
    )
    print(f"wavetime: warning: run excluded ({why}): {message}", file=sys.__stderr__)


def _ingest(raw: str, dest: str, reader: Mapping[str, Any]) -> tuple[pd.DataFrame, list[str]]:
    df, rejected = _read_with(raw, reader)
    if rejected:
        _warn_excluded(rejected)
    extra: dict[str, Any] = {"source": str(raw), "rejected": rejected, "units": CANONICAL_UNITS}
    if df.attrs.get("split"):
        # cut at position jumps or leader changes: the pieces and the one kept
        extra["split"] = df.attrs["split"]
    write_parquet(df, dest, params=reader, extra=extra)
    return df, [rejected] if rejected else []


#: units of the batch tables that have some (metadata ``units``)
_UNITS = {
    "newell": NEWELL_UNITS,
    "wave_travel_time": WTT_UNITS,
    "ou_robust": ROBUST_UNITS,
    "tau_models": units(TAU_MODELS_TABLE),
}


# The science of each batch step, one run at a time: (settings, {table: the run's table},
# run, dataset) -> the run's table. Each imports its step's module when called, so a step's
# job imports only that step's code: the tau~ comparison's costs ~0.2 s at start-up, the
# others a few ms, and the heavy libraries load inside the science functions.
def _newell(step: NewellStep, t: Mapping[str, pd.DataFrame], run: str, dataset: str) -> Any:
    from .analysis import calibrate_run  # lazy: see the comment above _newell

    return calibrate_run(t["canonical"], dataset=dataset, **to_params(step))


def _wave_travel_time(
    step: WaveTravelTimeStep, t: Mapping[str, pd.DataFrame], run: str, _: str
) -> Any:
    # lazy: see the comment above _newell
    from .analysis import wave_travel_time_run

    # a run left out by the Newell step (no pairs calibrated) has no tau~
    canon = t["canonical"] if len(t["newell"]) else t["canonical"].iloc[:0]
    return wave_travel_time_run(
        canon,
        t["newell"],
        dt_s=step.dt_s,
        segments=step.segments,
        segment_params=dict(step.segment_params),
    )


def _adf_vasicek(step: AdfVasicekStep, t: Mapping[str, pd.DataFrame], run: str, _: str) -> Any:
    from .analysis import stationarity_run  # lazy: see the comment above _newell

    return stationarity_run(t["wave_travel_time"], run=run, dt_s=step.dt_s, adf=to_params(step.adf))


def _ou_robust(step: OuRobustStep, t: Mapping[str, pd.DataFrame], run: str, _: str) -> Any:
    from .robust import robust_run  # lazy: see the comment above _newell

    wtt, canon, newell = t["wave_travel_time"], t["canonical"], t["newell"]
    if not len(wtt):  # no tau~ (a run left out by an earlier step): no series to fit
        canon, newell = canon.iloc[:0], newell.iloc[:0]
    return robust_run(
        wtt,
        canon,
        newell,
        run=run,
        dt_s=step.dt_s,
        step_s=step.step_s,
        min_obs=step.min_obs,
        smoothing_s=step.smoothing_s,
    )


def _ou_by_interval(step: OuByIntervalStep, t: Mapping[str, pd.DataFrame], run: str, _: str) -> Any:
    from .robust import by_interval_run  # lazy: see the comment above _newell

    return by_interval_run(
        t["wave_travel_time"], run=run, dt_s=step.dt_s, intervals_s=list(step.intervals_s)
    )


def _adequacy(step: AdequacyStep, t: Mapping[str, pd.DataFrame], run: str, _: str) -> Any:
    from .robust import adequacy_run  # lazy: see the comment above _newell

    return adequacy_run(
        t["wave_travel_time"],
        run=run,
        dt_s=step.dt_s,
        lags=step.ljung_box_lags,
        regression=step.regression,
    )


def _tau_models(step: TauModelsStep, t: Mapping[str, pd.DataFrame], run: str, _: str) -> Any:
    from .tau_models import tau_models_run  # lazy: see the comment above _newell

    return tau_models_run(
        t["wave_travel_time"],
        t["canonical"],
        run=run,
        dt_s=step.dt_s,
        step_s=step.step_s,
        smoothing_s=step.smoothing_s,
        min_obs=step.min_obs,
        speed=step.speed,
        newell=t["newell"],
    )


def _tau_models_steps(
    step: TauModelsStepsStep, t: Mapping[str, pd.DataFrame], run: str, _: str
) -> Any:
    # lazy: see the comment above _newell
    from .tau_models import tau_models_steps_run

    return tau_models_steps_run(
        t["wave_travel_time"],
        t["tau_models"],
        run=run,
        dt_s=step.dt_s,
        steps_s=list(step.steps_s),
        min_obs=step.min_obs,
    )


#: each batch step of :data:`wavetime.workflow.steps.BATCH_STEPS`: its settings class and
#: the function of one run
RUN_STEPS: dict[str, tuple[type, Callable[..., pd.DataFrame]]] = {
    "newell": (NewellStep, _newell),
    "wave_travel_time": (WaveTravelTimeStep, _wave_travel_time),
    "adf_vasicek": (AdfVasicekStep, _adf_vasicek),
    "ou_robust": (OuRobustStep, _ou_robust),
    "ou_by_interval": (OuByIntervalStep, _ou_by_interval),
    "adequacy": (AdequacyStep, _adequacy),
    "tau_models": (TauModelsStep, _tau_models),
    "tau_models_steps": (TauModelsStepsStep, _tau_models_steps),
}


def run_step(
    step: str,
    runs: Sequence[str],
    inputs: Mapping[str, Sequence[str]],
    output: str,
    params: Mapping[str, Any],
    *,
    dataset: str,
    on_bad_input: str = "stop",
) -> None:
    """Run one step of the analysis over a batch of runs, writing its batch table.

    Parameters
    ----------
    step
        A name of :data:`wavetime.workflow.steps.BATCH_STEPS` (and :data:`RUN_STEPS`).
    runs
        The batch's runs, in order.
    inputs
        What the step reads (``BATCH_STEPS[step].reads``): ``{"canonical": [canonical table
        per run]}`` (aligned with ``runs``) or ``{"bundle": [path]}`` (the batch's canonical
        tables in one batch table, written by :func:`split_file`), and ``{earlier step:
        [its batch table]}``.
    output
        The batch table to write (:mod:`wavetime.pipeline.batch_tables`).
    params
        The step's settings as the rule passes them
        (:func:`wavetime.workflow.settings.to_params`); also the output's ``config_hash``.
    dataset
        The data set (it enters the GA seeds, :func:`wavetime.meta.derive_seed`).
    on_bad_input
        ``reader.on_bad_input`` of the data set. A :class:`~wavetime.errors.WavetimeInputError`
        raised by the step for a run is re-raised naming the run's input (``stop``), or the
        run is left out like a rejected one: its table is empty and the message is carried
        in the batch table's ``rejected`` metadata, so the later steps, the gathers and the
        tables count it (``exclude``). The input rejections are carried from the canonical
        tables, or from the first batch table the step reads.
    """
    cls, fn = RUN_STEPS[step]
    settings: Any = from_params(cls, params)
    earlier = [name for name in BATCH_STEPS[step].reads if name != "canonical"]
    tables = {name: read_batch_runs(inputs[name][0]) for name in earlier}
    rejected: list[str] = []
    if earlier:
        rejected = list(read_metadata(inputs[earlier[0]][0]).get("rejected", []))
    sources: Iterator[tuple[str, pd.DataFrame | None, list[str], str]]
    if "canonical" in BATCH_STEPS[step].reads:
        sources = _canonical_inputs(runs, inputs)
    else:
        where = inputs[earlier[0]][0]
        sources = ((run, None, [], f"{where} (run {run})") for run in runs)
    out: dict[str, pd.DataFrame] = {}
    for run, canon, rej, source in sources:
        frames = {name: tables[name][run] for name in earlier}
        if canon is not None:
            frames["canonical"] = canon
        own: list[str] = []
        try:
            out[run] = fn(settings, frames, run, dataset)
        except WavetimeInputError as exc:
            # bad input found after ingest: the house policy applies here too, and the
            # message always names the input
            msg = str(exc) if source in str(exc) else f"{source}: {exc}"
            if on_bad_input != "exclude":
                raise WavetimeInputError(msg) from None
            msg = carried_message(WavetimeInputError(msg, exc.reason))  # with its reason code
            _warn_excluded(msg)
            own = [msg]
            out[run] = fn(settings, {k: v.iloc[:0] for k, v in frames.items()}, run, dataset)
        # an earlier step's batch table carries the canonical tables' rejections already
        rejected += own if earlier else [*rej, *own]
    extra = {"units": _UNITS[step]} if step in _UNITS else None
    write_batch_table(out, output, params, rejected, extra)


def _canonical_inputs(
    runs: Sequence[str], inputs: Mapping[str, Sequence[str]]
) -> Iterator[tuple[str, pd.DataFrame, list[str], str]]:
    """``(run, canonical table, carried rejections, source file)`` of each run of a batch."""
    if "bundle" in inputs:
        path = str(inputs["bundle"][0])
        tables = read_canonical([path])
        meta = read_metadata(path)
        by_run = meta.get("rejected_by_run") or {}  # track pieces carry no rejection
        for run in runs:
            source = f"{meta.get('source') or path} (run {run})"
            rej = [by_run[run]] if by_run.get(run) else []
            yield run, tables[run], rej, source
        return
    for run, path in zip(runs, inputs["canonical"], strict=True):
        path = str(path)
        source = str(read_metadata(path).get("source") or path)
        yield run, pd.read_parquet(path), rejections(path), source


def iter_canonical(paths: Sequence[str | Path]) -> Iterator[tuple[str, pd.DataFrame]]:
    """``(run, canonical table)`` from per-run canonical tables (``canonical/{run}.parquet``)
    and canonical batch bundles (``batches/canonical/{k}.parquet``), in order, one file in
    memory at a time."""
    for p in paths:
        if is_bundle(p):
            for run, df in read_batch_runs(p).items():
                df["run"] = run  # the str dtype of pd.Series([run] * len(df), dtype=str)
                yield run, df
        else:
            yield Path(p).name.removesuffix(".parquet"), pd.read_parquet(p)


def read_canonical(paths: Sequence[str | Path]) -> dict[str, pd.DataFrame]:
    """``{run: canonical table}`` of :func:`iter_canonical`."""
    return dict(iter_canonical(paths))


def is_bundle(path: str | Path) -> bool:
    """Whether a canonical file is a batch bundle (several runs) rather than one run's table."""
    return "runs" in read_metadata(path)


def ingest_records(paths: Sequence[str | Path]) -> list[dict[str, Any]]:
    """``{run, rejected, split}`` of every run of canonical tables and bundles, in order: what
    the end-of-run input summary counts (:func:`wavetime.io.rejection_summary`). Track
    pieces are never rejected one by one; the pieces of a ``keep_pieces: all`` run file
    share its split record, and a refused file is its one rejected run. A bundle is read
    once, not per run."""
    out: list[dict[str, Any]] = []
    for p in paths:
        meta = read_metadata(p)
        if "runs" in meta:
            by_run = meta.get("rejected_by_run") or {}
            split = meta.get("split")
            out += [
                {"run": r, "rejected": by_run.get(r), "split": None if by_run.get(r) else split}
                for r in meta["runs"]
            ]
        else:
            run = Path(p).name.removesuffix(".parquet")
            out.append({"run": run, "rejected": meta.get("rejected"), "split": meta.get("split")})
    return out


def read_pair_tables(
    canon_files: Sequence[str],
    canon_counts: Sequence[Sequence[Any]],
    wtt_files: Sequence[str],
    wtt_counts: Sequence[Sequence[Any]],
) -> tuple[dict[tuple[str, str], pd.DataFrame], dict[tuple[str, str], pd.DataFrame]]:
    """Every run's canonical table and τ̃ of several data sets, keyed ``(dataset, run)``.

    The files come as the workflow passes them: one flat list per kind, cut back into data
    sets by ``[[dataset, count], ...]`` (:func:`wavetime.pipeline.batch_tables.by_dataset`).
    """
    canon: dict[tuple[str, str], pd.DataFrame] = {}
    wtt: dict[tuple[str, str], pd.DataFrame] = {}
    for d, files in by_dataset(canon_files, canon_counts).items():
        canon |= {(d, r): df for r, df in iter_canonical(files)}
    for d, files in by_dataset(wtt_files, wtt_counts).items():
        wtt |= {(d, r): df for r, df in iter_batches(files)}
    return canon, wtt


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
    chosen = reader.get("vehicles", {}).get(run)
    if chosen is not None:  # this file's own vehicles (datasets.X.vehicles_by_run)
        out["options"] = dict(out["options"]) | {"vehicles": chosen}
    return out


def _read_tracks(
    path: str | Path, fmt: str, limits: Any, on_bad_input: str = "stop"
) -> pd.DataFrame:
    # lazy: the readers (~0.4 s), ingest jobs only
    from ..io import read_highd, read_ngsim_tracks

    if fmt == "ngsim":  # an export's faults by rule: refused (stop) or left out (exclude)
        return read_ngsim_tracks(path, limits=limits, on_bad_input=on_bad_input)
    if fmt == "highd":
        return read_highd(path, dt_s=limits.dt_s, limits=limits)
    raise ValueError(f"not a track format: {fmt!r}")


def _track_pieces(
    tracks: pd.DataFrame, path: str | Path, lim: Any, policy: str, options: Mapping[str, Any]
) -> Any:
    """A track file's runs: its leader-follower pairs (:func:`wavetime.io.pairs_from_tracks`),
    or its K-vehicle platoon pieces under ``platoon_vehicles: K``
    (:func:`wavetime.io.platoons_from_tracks`)."""
    # lazy: the readers (~0.4 s), ingest jobs only
    from ..io import pairs_from_tracks, platoons_from_tracks

    k = options.get("platoon_vehicles")
    if k is None:
        return pairs_from_tracks(tracks, source=path, limits=lim, on_bad_input=policy)
    return platoons_from_tracks(tracks, n_vehicles=k, source=path, limits=lim, on_bad_input=policy)


def file_runs(
    path: str | Path,
    fmt: str,
    limits: Mapping[str, Any],
    options: Mapping[str, Any] | None = None,
) -> tuple[list[str], dict]:
    """The runs and a summary of one file of many runs
    (:func:`wavetime.workflow.discovery.multi_run`).

    Parameters
    ----------
    path
        An NGSIM file or a highD ``*_tracks.csv`` (its kept leader-follower pieces), or a
        run file read with ``keep_pieces: "all"`` (its kept pieces).
    fmt
        ``"ngsim"``, ``"highd"``, ``"tidy"``, ``"pairs"`` or ``"openacc"``.
    limits
        :class:`wavetime.io.ReaderLimits` fields (``min_duration_s`` drops short pieces).
    options
        The reader options of a run-file format.

    Returns
    -------
    (runs, summary)
        The run names, sorted, and the pairing summary (track files) or ``{"kept": n,
        "rejected": 0 | 1}``. A file the reader refuses (a track file or a run file) is
        listed as its one run (:func:`wavetime.io.run_name`): its ingest job then stops or
        excludes it, by the data set's ``on_bad_input``, as for any run file.
    """
    from ..io import ReaderLimits  # lazy: the readers (~0.4 s), ingest jobs only

    lim = ReaderLimits(**limits)
    if fmt in TRACK_FORMATS:
        try:
            # listed as under exclude (a fault costs only what it touches): under stop the
            # file's ingest job then stops with the reader's line, nothing left behind
            tracks = _read_tracks(path, fmt, lim, "exclude")
            pieces = _track_pieces(tracks, path, lim, "exclude", options or {})
        except WavetimeInputError:
            return [run_name(path)], {"kept": 0, "rejected": 1}
        kept = pieces.pieces.loc[pieces.pieces["kept"], "run"]
        return sorted(str(r) for r in kept), dict(pieces.summary)
    reader = {"format": fmt, "limits": limits, "options": dict(options or {})}
    tables, rejected, split = _file_pieces(path, reader | {"on_bad_input": "exclude"})
    if rejected:
        return [run_name(path)], {"kept": 0, "rejected": 1}
    summary = {"kept": len(tables), "rejected": 0}
    dropped = len((split or {}).get("pieces_s") or []) - len(tables)
    if dropped > 0:  # pieces shorter than min_duration_s (the input summary counts them)
        summary["dropped_short"] = dropped
    return sorted(tables), summary


def _file_pieces(
    path: str | Path, reader: Mapping[str, Any]
) -> tuple[dict[str, pd.DataFrame], str | None, dict | None]:
    """``({run: canonical table}, rejection, split record)`` of a run file read with its
    reader parameters (:func:`wavetime.io.read_or_reject`; ``keep_pieces: all`` gives one
    run per kept piece)."""
    df, rejected = _read_with(path, reader)
    if rejected:
        return {}, rejected, None
    tables = {str(r): g.reset_index(drop=True) for r, g in df.groupby("run", sort=False)}
    return tables, None, df.attrs.get("split")


def split_file(
    path: str | Path,
    runs: Sequence[str],
    outputs: Sequence[str],
    reader: Mapping[str, Any],
    bundles: Mapping[str, Sequence[str]] | None = None,
) -> dict[str, int]:
    """Ingest of a file of many runs: read it once, write every run as a canonical table.

    A track file (NGSIM, highD) holds its kept leader-follower pieces, a run file read with
    ``keep_pieces: all`` its kept pieces (:func:`file_runs`).

    Parameters
    ----------
    path
        The NGSIM file or highD ``*_tracks.csv``.
    runs, outputs
        The runs the DAG expects (:func:`file_runs` at DAG-build time) and their canonical
        paths, aligned. A file whose pieces differ from ``runs`` is an error (the DAG is
        stale: the file changed after its pieces were listed).
    reader
        The reader parameters (``format, limits, options, on_bad_input``) as for one run;
        they are each output's ``config_hash``.
    bundles
        ``{bundle path: [runs]}``: also write each batch's canonical tables as one batch table
        (:mod:`wavetime.pipeline.batch_tables`; an analysis batch's single input,
        :func:`run_step`).

    Returns
    -------
    dict
        The pairing summary (pieces, kept, dropped short, ended by reason).
    """
    from ..io import ReaderLimits  # lazy: the readers (~0.4 s), ingest jobs only

    bundles = bundles or {}
    if reader["format"] not in TRACK_FORMATS:
        return _split_run_file(path, runs, outputs, reader, bundles)
    lim = ReaderLimits(**reader["limits"])
    try:
        policy = reader["on_bad_input"]
        tracks = _read_tracks(path, reader["format"], lim, policy)
        pieces = _track_pieces(tracks, path, lim, policy, reader["options"])
    except WavetimeInputError as exc:
        if reader["on_bad_input"] != "exclude":
            raise
        return _write_refused(path, carried_message(exc), runs, outputs, reader, bundles)
    del tracks
    summary = dict(pieces.summary)
    have = [str(r) for r in pieces.pieces.loc[pieces.pieces["kept"], "run"]]
    extra = {"source": str(path), "rejected": None, "units": CANONICAL_UNITS, "pairing": summary}
    _write_file_runs(path, have, pieces.run_table, runs, outputs, reader, bundles, extra)
    return summary


def _split_run_file(
    path: str | Path,
    runs: Sequence[str],
    outputs: Sequence[str],
    reader: Mapping[str, Any],
    bundles: Mapping[str, Sequence[str]],
) -> dict[str, int]:
    """:func:`split_file` of a run file read with ``keep_pieces: all``: each kept piece
    written as its own canonical run; a file refused under ``on_bad_input: exclude`` is its
    one run, empty, carrying the message (as :func:`ingest_batch` writes it)."""
    tables, rejected, split = _file_pieces(path, reader)  # raises under on_bad_input: stop
    if rejected:
        return _write_refused(path, rejected, runs, outputs, reader, bundles)
    extra: dict[str, Any] = {"source": str(path), "rejected": None, "units": CANONICAL_UNITS}
    if split:
        extra["split"] = split
    _write_file_runs(path, list(tables), tables.__getitem__, runs, outputs, reader, bundles, extra)
    return {"kept": len(tables), "rejected": 0}


def _write_refused(
    path: str | Path,
    rejected: str,
    runs: Sequence[str],
    outputs: Sequence[str],
    reader: Mapping[str, Any],
    bundles: Mapping[str, Sequence[str]],
) -> dict[str, int]:
    """A file of many runs refused under ``on_bad_input: exclude``: its one run
    (:func:`wavetime.io.run_name`), empty, carrying the message, as :func:`ingest_batch`
    writes a refused run file; the bundle carries it per run (``rejected_by_run``)."""
    from ..io import empty_canonical  # lazy: the readers (~0.4 s), ingest jobs only

    _warn_excluded(rejected)
    extra = {"source": str(path), "rejected": rejected, "units": CANONICAL_UNITS}
    empty = empty_canonical()
    _write_file_runs(path, [run_name(path)], lambda _: empty, runs, outputs, reader, bundles, extra)
    return {"kept": 0, "rejected": 1}


def _write_file_runs(
    path: str | Path,
    have: Sequence[str],
    table: Callable[[str], pd.DataFrame],
    runs: Sequence[str],
    outputs: Sequence[str],
    reader: Mapping[str, Any],
    bundles: Mapping[str, Sequence[str]],
    extra: Mapping[str, Any],
) -> None:
    """Write the runs ``have`` of a file of many runs (``table(run)`` gives each), after
    checking they are the runs the DAG expects; each batch's also as one bundle (a refused
    file's, ``extra["rejected"]``, also carried per run as ``rejected_by_run``)."""
    if sorted(have) != sorted(runs):
        raise WavetimeInputError(
            f"{path}: found {len(have)} leader-follower pieces or runs, the workflow expected "
            f"{len(runs)}; expected the file unchanged since its pieces were listed "
            "(rerun Snakemake to list them again)"
        )
    # each run's table built once, for its canonical file and its batch's bundle (a bundle
    # at a time: a 10^4-piece file's tables are not all held at once)
    dest_of = dict(zip(runs, outputs, strict=True))
    rejected = extra.get("rejected")
    for dest, members in bundles.items():
        frames: dict[str, pd.DataFrame] = {}
        for r in members:
            frames[r] = frames_r = table(r)
            if r in dest_of:
                write_parquet(frames_r, dest_of.pop(r), params=reader, extra=extra)
        meta, carried = dict(extra), []
        if rejected:  # the refused file's one run
            meta["rejected_by_run"] = dict.fromkeys(members, str(rejected))
            carried = [str(rejected)]
        write_batch_table(frames, dest, reader, carried, meta)
    for run, dest in dest_of.items():  # runs in no bundle
        write_parquet(table(run), dest, params=reader, extra=extra)

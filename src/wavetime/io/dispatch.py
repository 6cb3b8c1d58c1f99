"""Format dispatch and the pipeline's bad-input policy (:func:`read_or_reject`)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import pandas as pd

from ..errors import Reason, WavetimeInputError, carried_message, input_error, reason_of
from ._shared import _DEFAULT_LIMITS, ReaderLimits
from .openacc import read_openacc
from .pairs import read_pairs
from .tidy import read_tidy

_READERS = {"tidy": read_tidy, "pairs": read_pairs, "openacc": read_openacc}
_READER_OPTIONS = {
    "tidy": ("split_at_jumps", "keep_pieces", "split_at_gaps"),
    "pairs": ("time_column", "split_at_jumps", "keep_pieces", "split_at_gaps"),
    "openacc": (
        "split_at_jumps",
        "keep_pieces",
        "split_at_gaps",
        "position_method",
        "vehicles",
        "latlon_unit",
        "max_position_gap_s",
        "max_jump_m",
        "time_window_s",
    ),
}


def read_trajectories(
    path: str | Path, fmt: str, limits: ReaderLimits = _DEFAULT_LIMITS, **options: Any
) -> pd.DataFrame:
    """Read ``path`` in format ``fmt`` ("tidy" | "pairs" | "openacc") into the canonical table.

    Parameters
    ----------
    path
        The raw file of one run.
    fmt
        The format name (config ``datasets.<name>.format``).
    limits
        Passed to the reader.
    **options
        Format options: every format accepts ``split_at_jumps``, ``keep_pieces`` and
        ``split_at_gaps``;
        ``pairs`` also
        ``time_column``; ``openacc`` also ``position_method``, ``vehicles``,
        ``latlon_unit``, ``max_position_gap_s``, ``max_jump_m``, ``time_window_s``.
    """
    if fmt not in _READERS:
        raise input_error(
            path, "format", repr(fmt), f"one of {sorted(_READERS)}", reason=Reason.BAD_OPTION
        )
    unknown = sorted(set(options) - set(_READER_OPTIONS[fmt]))
    if unknown:
        allowed = ", ".join(_READER_OPTIONS[fmt]) or "none"
        raise input_error(
            path,
            f"format '{fmt}' options",
            f"unknown option(s) {unknown}",
            f"options: {allowed}",
            reason=Reason.BAD_OPTION,
        )
    return _READERS[fmt](path, limits, **options)


def empty_canonical() -> pd.DataFrame:
    """A canonical table with no rows (the stand-in for a run rejected on input)."""
    return pd.DataFrame(
        {
            "run": pd.Series([], dtype=object),
            "vehicle": pd.Series([], dtype="int64"),
            "time_s": pd.Series([], dtype="float64"),
            "position_m": pd.Series([], dtype="float64"),
            "speed_mps": pd.Series([], dtype="float64"),
        }
    )


def read_or_reject(
    path: str | Path,
    fmt: str,
    limits: ReaderLimits = _DEFAULT_LIMITS,
    on_bad_input: str = "stop",
    **options: Any,
) -> tuple[pd.DataFrame, str | None]:
    """:func:`read_trajectories` with the pipeline's bad-input policy.

    Parameters
    ----------
    on_bad_input
        ``"stop"``: a :class:`~wavetime.errors.WavetimeInputError` propagates (the step fails
        with its one-line message). ``"exclude"``: the run is kept out of the analysis — an
        empty canonical table is returned with the message, which downstream steps carry in
        their metadata so the tables count the run as excluded, and why (the message ends
        with its reason code, :func:`wavetime.errors.carried_message`).

    Returns
    -------
    (table, message)
        ``message`` is None for an accepted run. A run all of whose pairs are stationary
        (``limits.stationary_speed_mps``) is left out under either policy, with a message
        (reason ``stationary``); the pieces of a file of several runs that are, are dropped
        (``attrs["stationary_runs_left_out"]``).
    """
    if on_bad_input not in ("stop", "exclude"):
        raise input_error(
            "config",
            "key 'reader.on_bad_input'",
            repr(on_bad_input),
            "'stop' or 'exclude'",
            reason=Reason.BAD_OPTION,
        )
    try:
        df = read_trajectories(path, fmt, limits, **options)
    except WavetimeInputError as exc:
        if on_bad_input == "stop":
            raise
        return empty_canonical(), carried_message(exc)
    return _without_stationary_runs(df, path, limits)


def _without_stationary_runs(
    df: pd.DataFrame, path: str | Path, limits: ReaderLimits
) -> tuple[pd.DataFrame, str | None]:
    """Leave out the runs of ``df`` all of whose pairs are stationary (a queue at a signal:
    no wave for eq. 4; :func:`wavetime.io._cuts.stationary_pairs`), under either policy:
    not an error, a run that carries nothing to analyse. Returns the rest (or an empty
    table and the carried message, reason ``stationary``, when nothing is left)."""
    flagged = df.attrs.get("stationary_pairs") or []
    if not flagged:
        return df, None
    n_pairs = {str(r): int(g["vehicle"].nunique()) - 1 for r, g in df.groupby("run", sort=False)}
    by_run: dict[str, list[dict[str, Any]]] = {}
    for pair in flagged:
        by_run.setdefault(str(pair["run"]), []).append(pair)
    gone = [r for r, pairs in by_run.items() if len(pairs) == n_pairs.get(r, -1)]
    if not gone:
        return df, None
    first = by_run[gone[0]][0]
    message = carried_message(
        input_error(
            path,
            f"run '{gone[0]}'" + (f" and {len(gone) - 1} more" if len(gone) > 1 else ""),
            f"a stationary pair: the leader (vehicle {first['leader']}) moves "
            f"{first['leader_travel_m']:.3g} m, a mean speed of "
            f"{first['leader_mean_speed_mps']:.3g} m/s",
            f"a leader mean speed of at least reader.stationary_speed_mps = "
            f"{limits.stationary_speed_mps:g} m/s (a queue at a signal carries no wave for "
            "eq. 4: the run is left out; stationary_speed_mps: 0 keeps it)",
            reason=Reason.STATIONARY,
        )
    )
    keep = ~df["run"].astype(str).isin(gone)
    if not keep.any():
        return empty_canonical(), message
    out = df.loc[keep].reset_index(drop=True)
    out.attrs = dict(df.attrs)
    out.attrs["stationary_runs_left_out"] = gone
    split = out.attrs.get("split")
    if split and "runs" in split:
        kept = [i for i, r in enumerate(split["runs"]) if r not in gone]
        split = dict(split)
        split["runs"] = [split["runs"][i] for i in kept]
        split["kept_s"] = [split["kept_s"][i] for i in kept]
        out.attrs["split"] = split
    return out, None


def rejection_reason(message: str) -> str:
    """The reason of a carried rejection message, as the summary prints it.

    Parameters
    ----------
    message
        A rejection as carried in metadata (:func:`read_or_reject`,
        :func:`wavetime.errors.carried_message`): it ends with the reader's reason code.

    Returns
    -------
    str
        The :attr:`wavetime.errors.Reason.label` of that code (e.g. ``"position jump"``,
        ``"gap longer than max_gap_s"``); ``"other bad input"`` for a message without a
        code. The code is the one the reader raised; the text is never searched.
    """
    return reason_of(message).label


def rejection_counts(messages: Sequence[str]) -> dict[str, int]:
    """``{reason: count}`` of rejection messages, most frequent first (then by name)."""
    counts: dict[str, int] = {}
    for m in messages:
        r = rejection_reason(m)
        counts[r] = counts.get(r, 0) + 1
    return dict(sorted(counts.items(), key=lambda kv: (-kv[1], kv[0])))


def rejection_summary(
    records: Mapping[str, Sequence[Mapping[str, Any]]],
    files: Mapping[str, Sequence[Mapping[str, Any]]] | None = None,
) -> list[str]:
    """The end-of-run summary: runs read, kept, excluded, counted by reason, per data set.

    Parameters
    ----------
    records
        ``{dataset: [{"run": ..., "rejected": message or None, "split": dict or None}]}``
        (the ingest metadata of every run that was read); a record may also carry
        ``"stationary"`` (the run's stationary pairs, :func:`validate_canonical`) and
        ``"zeroed_speeds"`` (small negative speeds set to 0).
    files
        ``{dataset: [file summary]}`` of the files of many runs (track files, run files
        cut into pieces): ``file`` (name) and, where known, ``pieces, kept,
        dropped_short, stationary, zeroed_speeds``, ``faults`` (``{reason code: n}``:
        rows, records or stretches left out under ``on_bad_input: exclude``) and
        ``groups`` (``[{"label": ..., "kept": n}]``: the recording periods and locations
        a track file was split into); ``rejected: 1`` marks a file refused as a whole (its
        one run is counted among the excluded, not as a file that yielded nothing).

    Returns
    -------
    list of str
        One line per data set (``"hefei: 10 runs read, 10 kept, 0 excluded"``), with the
        excluded runs counted by reason, the runs cut at jumps or leader changes, the
        stationary pairs flagged, and per data set of many-run files the pieces dropped
        as shorter than ``min_duration_s``, the faults left out (by reason), the files
        that yielded no run (by name) and the periods/locations each file was split into.
    """
    files = files or {}
    lines = []
    for ds in sorted(set(records) | set(files)):
        recs = list(records.get(ds, []))
        bad = [str(r["rejected"]) for r in recs if r.get("rejected")]
        kept_split = [r["split"] for r in recs if r.get("split") and not r.get("rejected")]
        cut = sum(1 for sp in kept_split if "runs" not in sp)  # longest piece kept
        pieces = len(kept_split) - cut  # keep_pieces: all, one run per piece
        line = f"{ds}: {len(recs)} run(s) read, {len(recs) - len(bad)} kept, {len(bad)} excluded"
        if bad:
            line += " (" + ", ".join(f"{n} {r}" for r, n in rejection_counts(bad).items()) + ")"
        if cut:
            line += f"; {cut} kept run(s) cut at jumps or leader changes (longest piece kept)"
        if pieces:
            line += f"; {pieces} kept run(s) are pieces of runs cut at jumps or leader changes"
        dropped = _dropped_run_pieces(kept_split)
        stationary = sum(1 for r in recs if r.get("stationary") and not r.get("rejected"))
        zeroed = sum(int(r.get("zeroed_speeds") or 0) for r in recs)
        line += _files_part(list(files.get(ds, [])), dropped, stationary, zeroed)
        lines.append(line)
    return lines


def _dropped_run_pieces(splits: Sequence[Mapping[str, Any]]) -> int:
    """Pieces of cut run files left out as shorter than ``min_duration_s`` (each file once)."""
    seen: dict[str, int] = {}
    for sp in splits:
        key = repr(sp.get("runs") or sp)
        kept = sp.get("runs")
        n_kept = len(kept) if kept else 1
        seen[key] = max(0, len(sp.get("pieces_s") or []) - n_kept)
    return sum(seen.values())


def _files_part(
    files: Sequence[Mapping[str, Any]], dropped: int, stationary: int, zeroed: int
) -> str:
    """The many-run files' part of a summary line (:func:`rejection_summary`)."""
    out = ""
    dropped += sum(int(f.get("dropped_short") or 0) for f in files)
    left_out = sum(int(f.get("stationary") or 0) for f in files)
    zeroed += sum(int(f.get("zeroed_speeds") or 0) for f in files)
    if dropped:
        out += f"; {dropped} piece(s) dropped as shorter than min_duration_s"
    if left_out:
        out += f"; {left_out} stationary piece(s) left out (leader hardly moves)"
    if stationary:
        out += f"; {stationary} kept run(s) with a stationary pair (flagged)"
    if zeroed:
        out += f"; {zeroed} small negative speed(s) set to 0"
    faults: dict[str, int] = {}
    for f in files:
        for code, n in (f.get("faults") or {}).items():
            label = Reason(code).label if code in _CODES else str(code)
            faults[label] = faults.get(label, 0) + int(n)
    if faults:
        items = sorted(faults.items(), key=lambda kv: (-kv[1], kv[0]))
        out += "; left out under exclude: " + ", ".join(f"{n} {r}" for r, n in items)
    empty = [str(f["file"]) for f in files if f.get("kept") == 0 and not f.get("rejected")]
    if empty:
        out += f"; {len(empty)} file(s) yielded no run: {', '.join(sorted(empty))}"
    for f in files:
        groups = f.get("groups") or []
        if len(groups) > 1:
            parts = ", ".join(f"{g['label']} {g.get('kept', 0)} run(s)" for g in groups)
            out += f"; {f['file']} split into {len(groups)} periods/locations ({parts})"
    return out


_CODES = {r.value for r in Reason}

"""Format dispatch and the pipeline's bad-input policy (:func:`read_or_reject`)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import pandas as pd

from ..errors import WavetimeInputError, input_error
from ._shared import _DEFAULT_LIMITS, ReaderLimits
from .openacc import read_openacc
from .pairs import read_pairs
from .tidy import read_tidy

_READERS = {"tidy": read_tidy, "pairs": read_pairs, "openacc": read_openacc}
_READER_OPTIONS = {
    "tidy": ("split_at_jumps", "keep_pieces"),
    "pairs": ("time_column", "split_at_jumps", "keep_pieces"),
    "openacc": (
        "split_at_jumps",
        "keep_pieces",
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
        Format options: every format accepts ``split_at_jumps`` and ``keep_pieces``;
        ``pairs`` also
        ``time_column``; ``openacc`` also ``position_method``, ``vehicles``,
        ``latlon_unit``, ``max_position_gap_s``, ``max_jump_m``, ``time_window_s``.
    """
    if fmt not in _READERS:
        raise input_error(path, "format", repr(fmt), f"one of {sorted(_READERS)}")
    unknown = sorted(set(options) - set(_READER_OPTIONS[fmt]))
    if unknown:
        allowed = ", ".join(_READER_OPTIONS[fmt]) or "none"
        raise input_error(
            path, f"format '{fmt}' options", f"unknown option(s) {unknown}", f"options: {allowed}"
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
        their metadata so the tables count the run as excluded, and why.

    Returns
    -------
    (table, message)
        ``message`` is None for an accepted run.
    """
    if on_bad_input not in ("stop", "exclude"):
        raise input_error(
            "config", "key 'reader.on_bad_input'", repr(on_bad_input), "'stop' or 'exclude'"
        )
    try:
        return read_trajectories(path, fmt, limits, **options), None
    except WavetimeInputError as exc:
        if on_bad_input == "stop":
            raise
        return empty_canonical(), str(exc)


#: (pattern in a reader's message, reason) — the first match names the reason of a rejection
_REASONS = (
    ("a backward move of", "backward move"),
    ("a position jump", "position jump"),
    ("a run cut into pieces", "pieces shorter than min_duration_s"),
    ("a gap of", "gap longer than max_gap_s"),
    ("without a usable position", "GNSS dropout"),
    ("a sampling step of", "sampling step is not dt_s"),
    ("a median step of", "sampling step is not dt_s"),
    ("a run of", "run shorter than min_duration_s"),
    ("follower (vehicle", "follower ahead of its leader"),
    ("ahead of the leader", "follower ahead of its leader"),
    ("speed", "speed out of range"),
    ("no column", "missing column"),
    ("non-numeric", "non-numeric cell"),
    ("empty cell or NaN", "empty cell or NaN"),
    ("vehicle(s)", "too few or missing vehicles"),
    ("vehicles [", "too few or missing vehicles"),
    ("degrees", "lat/lon in degrees"),
)


def rejection_reason(message: str) -> str:
    """A short reason for a reader's rejection message (for counts by reason).

    Parameters
    ----------
    message
        A :class:`~wavetime.errors.WavetimeInputError` message.

    Returns
    -------
    str
        E.g. ``"position jump"``, ``"gap longer than max_gap_s"``; ``"other bad input"``
        when no known pattern matches.
    """
    found = message.split(": found ", 1)[-1]
    for pattern, reason in _REASONS:
        if pattern in found:
            return reason
    return "other bad input"


def rejection_counts(messages: Sequence[str]) -> dict[str, int]:
    """``{reason: count}`` of rejection messages, most frequent first (then by name)."""
    counts: dict[str, int] = {}
    for m in messages:
        r = rejection_reason(m)
        counts[r] = counts.get(r, 0) + 1
    return dict(sorted(counts.items(), key=lambda kv: (-kv[1], kv[0])))


def rejection_summary(records: Mapping[str, Sequence[Mapping[str, Any]]]) -> list[str]:
    """The end-of-run summary: runs read, kept, excluded, counted by reason, per data set.

    Parameters
    ----------
    records
        ``{dataset: [{"run": ..., "rejected": message or None, "split": dict or None}]}``
        (the ingest metadata of every run that was read).

    Returns
    -------
    list of str
        One line per data set (``"hefei: 10 runs read, 10 kept, 0 excluded"``), with the
        excluded runs counted by reason and the runs cut at jumps or leader changes.
    """
    lines = []
    for ds in sorted(records):
        recs = list(records[ds])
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
        lines.append(line)
    return lines

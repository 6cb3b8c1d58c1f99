"""User-facing errors: one line naming the file, the row or column, what was found and expected."""

from __future__ import annotations

import logging
import re
import sys
import warnings
from collections.abc import Iterator
from contextlib import contextmanager
from enum import Enum


class Reason(str, Enum):
    """Why an input was refused: the one enumeration of refusal reasons.

    Every :class:`WavetimeInputError` a reader raises carries one (``exc.reason``); the
    input summary and the tables' notes count refusals by it (never by the message text).
    The value is the machine code (``"gap_too_long"``), :attr:`label` the words the
    summary prints.
    """

    FILE = "file"
    LAYOUT = "layout"
    MISSING_COLUMN = "missing_column"
    NON_NUMERIC = "non_numeric"
    EMPTY_CELL = "empty_cell"
    TRUNCATED_LINE = "truncated_line"
    DUPLICATE_RECORD = "duplicate_record"
    NEGATIVE_SPEED = "negative_speed"
    SPEED_TOO_HIGH = "speed_too_high"
    TIME_ORDER = "time_order"
    SAMPLING_STEP = "sampling_step"
    GAP_TOO_LONG = "gap_too_long"
    FRAMES_MISSING = "frames_missing"
    ID_REUSED = "id_reused"
    LEADER_ABSENT = "leader_absent"
    RUN_TOO_SHORT = "run_too_short"
    PIECES_TOO_SHORT = "pieces_too_short"
    TOO_FEW_VEHICLES = "too_few_vehicles"
    VEHICLE_MISSING = "vehicle_missing"
    FOLLOWER_AHEAD = "follower_ahead"
    BACKWARD_MOVE = "backward_move"
    POSITION_JUMP = "position_jump"
    GNSS_DROPOUT = "gnss_dropout"
    GNSS_GEOMETRY = "gnss_geometry"
    LATLON_DEGREES = "latlon_degrees"
    BAD_VALUE = "bad_value"
    BAD_OPTION = "bad_option"
    STATIONARY = "stationary"
    OTHER = "other"

    @property
    def label(self) -> str:
        """The words the input summary prints for this reason."""
        return _LABELS[self]


_LABELS = {
    Reason.FILE: "unreadable file",
    Reason.LAYOUT: "wrong layout",
    Reason.MISSING_COLUMN: "missing column",
    Reason.NON_NUMERIC: "non-numeric cell",
    Reason.EMPTY_CELL: "empty cell or NaN",
    Reason.TRUNCATED_LINE: "truncated line",
    Reason.DUPLICATE_RECORD: "conflicting duplicate record",
    Reason.NEGATIVE_SPEED: "negative speed",
    Reason.SPEED_TOO_HIGH: "speed above max_speed_mps",
    Reason.TIME_ORDER: "time going backwards or repeated",
    Reason.SAMPLING_STEP: "sampling step is not dt_s",
    Reason.GAP_TOO_LONG: "gap longer than max_gap_s",
    Reason.FRAMES_MISSING: "frames missing inside a trajectory",
    Reason.ID_REUSED: "vehicle id reused",
    Reason.LEADER_ABSENT: "preceding vehicle absent",
    Reason.RUN_TOO_SHORT: "run shorter than min_duration_s",
    Reason.PIECES_TOO_SHORT: "pieces shorter than min_duration_s",
    Reason.TOO_FEW_VEHICLES: "too few vehicles",
    Reason.VEHICLE_MISSING: "vehicle missing from the platoon",
    Reason.FOLLOWER_AHEAD: "follower ahead of its leader",
    Reason.BACKWARD_MOVE: "backward move",
    Reason.POSITION_JUMP: "position jump",
    Reason.GNSS_DROPOUT: "GNSS dropout",
    Reason.GNSS_GEOMETRY: "GNSS positions off the platoon",
    Reason.LATLON_DEGREES: "lat/lon in degrees",
    Reason.BAD_VALUE: "value out of range",
    Reason.BAD_OPTION: "bad reader option",
    Reason.STATIONARY: "stationary pair (leader hardly moves)",
    Reason.OTHER: "other bad input",
}


class WavetimeInputError(ValueError):
    """Bad input found by a reader or a validator.

    The message is complete and meant for the user as is: it names the file, the row or
    column, what was found and what was expected. ``reason`` (a :class:`Reason`) says why,
    as a code.
    """

    def __init__(self, message: str, reason: Reason = Reason.OTHER) -> None:
        super().__init__(message)
        self.reason = Reason(reason)


#: how a carried rejection message ends: `` [reason: <code>]`` (:func:`carried_message`)
_TAG = re.compile(r" \[reason: ([a-z_]+)\]$")


def carried_message(exc: WavetimeInputError) -> str:
    """The message of a refusal as carried in metadata: the text, then its reason code.

    ``"<message> [reason: gap_too_long]"``; :func:`reason_of` reads the code back. The code
    is the one the reader raised (``exc.reason``), not derived from the text.
    """
    text = str(exc)
    if _TAG.search(text):
        return text
    return f"{text} [reason: {exc.reason.value}]"


def reason_of(message: str) -> Reason:
    """The :class:`Reason` a carried message (:func:`carried_message`) ends with;
    :attr:`Reason.OTHER` for a message without one."""
    m = _TAG.search(message.rstrip())
    if m is None:
        return Reason.OTHER
    try:
        return Reason(m.group(1))
    except ValueError:
        return Reason.OTHER


def input_error(
    path: object, where: str, found: str, expected: str, reason: Reason = Reason.OTHER
) -> WavetimeInputError:
    """Build a :class:`WavetimeInputError` with the house message format.

    Parameters
    ----------
    path
        The offending file (or config) path.
    where
        ``"row 17"``, ``"column 'speed_mps'"``, ``"key 'datasets.hefei.path'"`` …
    found, expected
        What was found there, and what was expected instead.

    Returns
    -------
    WavetimeInputError
        The exception, for the caller to ``raise``.
    """
    return WavetimeInputError(f"{path}: {where}: found {found}; expected {expected}", reason)


@contextmanager
def user_errors(log_path: str | None = None) -> Iterator[None]:
    """Run a pipeline step so that bad input ends in one line, not a traceback.

    Inside the block, warnings and ``logging`` go to ``log_path`` (when given). A
    :class:`WavetimeInputError` is written as ``wavetime: error: <message>`` to the log and
    to the terminal's stderr, and the process exits with status 1 (the workflow engine then
    removes the step's incomplete outputs; the writers in :mod:`wavetime.meta` are atomic,
    so no partial file exists under a final name anyway). Other exceptions are programming
    errors and propagate with their traceback (into the log).

    Parameters
    ----------
    log_path
        A file that receives the step's log.
    """
    terminal = sys.stderr
    # the log stays open for the whole block and is closed in ``finally``
    log = open(log_path, "w") if log_path else None  # noqa: SIM115 - closed in the finally below
    if log is not None:
        sys.stderr = log
        logging.basicConfig(stream=log, level=logging.INFO, force=True)
        warnings.simplefilter("default")
    try:
        yield
    except WavetimeInputError as exc:
        line = f"wavetime: error: {exc}"
        if log is not None:
            print(line, file=log)
            log.flush()
        print(line, file=terminal)
        sys.exit(1)
    finally:
        if log is not None:
            sys.stderr = terminal
            log.close()

"""User-facing errors: one line naming the file, the row or column, what was found and expected."""

from __future__ import annotations

import logging
import sys
import warnings
from collections.abc import Iterator
from contextlib import contextmanager


class WavetimeInputError(ValueError):
    """Bad input found by a reader or a validator.

    The message is complete and meant for the user as is: it names the file, the row or
    column, what was found and what was expected.
    """


def input_error(path: object, where: str, found: str, expected: str) -> WavetimeInputError:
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
    return WavetimeInputError(f"{path}: {where}: found {found}; expected {expected}")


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

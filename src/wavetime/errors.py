"""User-facing errors: one line naming the file, the row or column, what was found and expected."""

from __future__ import annotations

import sys
from contextlib import contextmanager
from typing import Iterator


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
    """
    return WavetimeInputError(f"{path}: {where}: found {found}; expected {expected}")


@contextmanager
def user_errors() -> Iterator[None]:
    """Turn a :class:`WavetimeInputError` into one line on stderr and exit status 1.

    Used by the thin workflow scripts, so the user sees the message and not a traceback.
    Snakemake then removes the job's (incomplete) outputs.
    """
    try:
        yield
    except WavetimeInputError as exc:
        print(f"wavetime: error: {exc}", file=sys.stderr)
        sys.exit(1)

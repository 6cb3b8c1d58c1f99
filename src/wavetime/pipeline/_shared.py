"""Private helpers shared by the modules of :mod:`wavetime.pipeline`."""

from __future__ import annotations

import pandas as pd


def _run_of(canon: pd.DataFrame) -> str:
    return str(canon["run"].iloc[0]) if len(canon) else ""

"""Tables 1-2 summaries of the per-series ADF and Vasicek results; see :mod:`wavetime.stats`."""

from __future__ import annotations

from typing import Any

import numpy as np
import pandas as pd

from ..errors import input_error


def summary_table(vasicek_df: pd.DataFrame, *, t_statistics: bool = True) -> pd.DataFrame:
    """Table 1/2 layout: statistics of α, μ, σ over the valid Vasicek fits (section 3.2, 4).

    Parameters
    ----------
    vasicek_df
        One row per series with columns ``alpha, mu, sigma, t_alpha, t_mu, t_sigma, valid``
        (as returned by :func:`vasicek_mle`).
    t_statistics
        False for fits without t-statistics (e.g. :func:`integrated_ou_mle`, whose intervals
        are reported elsewhere): the ``t_*`` columns are not needed and ``mean_abs_t`` is NaN.

    Returns
    -------
    pandas.DataFrame
        Rows ``alpha, mu, sigma`` (column ``parameter``), columns ``sample_size`` (number of
        valid fits), ``median``, ``mean``, ``std`` (ddof = 1), ``mean_abs_t``.
    """
    t_cols = ["t_alpha", "t_mu", "t_sigma"] if t_statistics else []
    need = ["alpha", "mu", "sigma", *t_cols, "valid"]
    missing = [c for c in need if c not in vasicek_df.columns]
    if missing:
        raise input_error("summary_table", "columns", f"missing {missing}", f"columns {need}")
    ok = vasicek_df[vasicek_df["valid"].astype(bool)]
    rows = []
    for p in ("alpha", "mu", "sigma"):
        vals = ok[p].to_numpy(dtype=float)
        n = int(vals.size)
        if t_statistics and n:
            mean_abs_t = float(np.mean(np.abs(ok[f"t_{p}"].to_numpy(dtype=float))))
        else:
            mean_abs_t = np.nan
        rows.append(
            {
                "parameter": p,
                "sample_size": n,
                "median": float(np.median(vals)) if n else np.nan,
                "mean": float(np.mean(vals)) if n else np.nan,
                "std": float(np.std(vals, ddof=1)) if n > 1 else np.nan,
                "mean_abs_t": mean_abs_t,
            }
        )
    return pd.DataFrame(rows).astype({"sample_size": "int64"})


def _reason(status: str) -> str:
    """Status category: the text before the first ':' (drops values such as η₁)."""
    return str(status).split(":")[0].strip()


def exclusion_summary(adf_df: pd.DataFrame, vasicek_df: pd.DataFrame) -> pd.DataFrame:
    """Count series by outcome of the ADF test and of the Vasicek fit.

    Parameters
    ----------
    adf_df
        One row per series with ``status`` and ``mean_reverting`` (from :func:`adf_test`).
    vasicek_df
        One row per series with ``status`` and ``valid`` (from :func:`vasicek_mle`).

    Returns
    -------
    pandas.DataFrame
        Columns ``stage`` (``"adf"`` / ``"vasicek"``), ``reason``, ``n_series``,
        ``excluded_from_table``. ADF rows: ``"mean-reverting"``, ``"unit root not rejected"``
        and one row per status category of untested series; Vasicek rows: ``"valid"`` and one
        row per status category of invalid fits (``excluded_from_table`` True). A status
        category is the status text before its first ':' (e.g. ``"eta1 outside (0,1)"``).
        Rows with zero count are omitted, except ``"mean-reverting"``,
        ``"unit root not rejected"`` and ``"valid"``.
    """
    rows: list[dict[str, Any]] = []
    adf_ok = adf_df["status"] == "ok"
    mr = adf_df["mean_reverting"].astype(bool)
    rows.append(
        {
            "stage": "adf",
            "reason": "mean-reverting",
            "n_series": int((adf_ok & mr).sum()),
            "excluded_from_table": False,
        }
    )
    rows.append(
        {
            "stage": "adf",
            "reason": "unit root not rejected",
            "n_series": int((adf_ok & ~mr).sum()),
            "excluded_from_table": False,
        }
    )
    for reason, n in sorted(adf_df.loc[~adf_ok, "status"].map(_reason).value_counts().items()):
        rows.append(
            {
                "stage": "adf",
                "reason": f"not tested: {reason}",
                "n_series": int(n),
                "excluded_from_table": False,
            }
        )
    valid = vasicek_df["valid"].astype(bool)
    rows.append(
        {
            "stage": "vasicek",
            "reason": "valid",
            "n_series": int(valid.sum()),
            "excluded_from_table": False,
        }
    )
    for reason, n in sorted(vasicek_df.loc[~valid, "status"].map(_reason).value_counts().items()):
        rows.append(
            {"stage": "vasicek", "reason": reason, "n_series": int(n), "excluded_from_table": True}
        )
    return pd.DataFrame(
        rows, columns=["stage", "reason", "n_series", "excluded_from_table"]
    ).astype({"n_series": "int64", "excluded_from_table": bool})


def mean_reverting_share(adf_df: pd.DataFrame) -> dict[str, Any]:
    """Share of series the ADF test finds mean-reverting, worded as in section 3.2.

    Parameters
    ----------
    adf_df
        One row per series with a boolean ``mean_reverting`` column. Every row counts in
        ``n`` (untested series count as not mean-reverting), as "618 trajectories of total 624".

    Returns
    -------
    dict
        ``k``, ``n``, ``share`` (k/n, NaN when n = 0) and ``text``, e.g.
        ``"618 of 624, 99.04 %"`` (``"0 of 0, n/a"`` when empty).
    """
    n = int(len(adf_df))
    k = int(adf_df["mean_reverting"].astype(bool).sum()) if n else 0
    if n == 0:
        return {"k": 0, "n": 0, "share": np.nan, "text": "0 of 0, n/a"}
    share = k / n
    return {"k": k, "n": n, "share": share, "text": f"{k} of {n}, {100.0 * share:.2f} %"}

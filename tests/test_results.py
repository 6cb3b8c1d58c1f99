"""Results as types: the estimators' dataclasses and the output tables built from their fields
(wavetime.results), checked against docs/DESIGN.md's output contract."""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path

import numpy as np
import pytest

from wavetime import results as R
from wavetime.stats import (
    adf_test,
    integrated_ou_mle,
    ljung_box_vasicek,
    median_interval,
    simulate_vasicek,
    stationarity_agreement,
    vasicek_mle,
)

DESIGN = Path(__file__).resolve().parents[1] / "docs" / "DESIGN.md"


def design_tables() -> dict[str, list[tuple[str, str]]]:
    """``{file: [(column, unit), ...]}`` from the ``#### `file` `` tables of the output contract."""
    text = DESIGN.read_text(encoding="utf-8")
    section = text[text.index("## Output contract") :]
    section = section[: section.index("\n## ", 3)]
    out: dict[str, list[tuple[str, str]]] = {}
    for block in re.split(r"\n#### ", section)[1:]:
        name = re.match(r"`([^`]+)`", block)
        assert name, block[:80]
        rows = []
        for line in block.splitlines()[1:]:
            if not line.startswith("|"):
                if rows:
                    break
                continue
            # split on unescaped pipes
            cells = [c.strip() for c in re.split(r"(?<!\\)\|", line.strip())[1:-1]]
            if cells[0] in ("column", "---"):
                continue
            rows.append((cells[0].strip("`"), cells[1]))
        out[name.group(1)] = rows
    return out


def test_design_output_contract_matches_the_tables_in_code():
    documented = design_tables()
    assert set(documented) == set(R.TABLES), set(documented) ^ set(R.TABLES)
    for name, table in R.TABLES.items():
        assert [c for c, _ in documented[name]] == R.columns(table), name
        assert {c: u for c, u in documented[name] if u} == R.units(table), name


def test_the_gathered_units_are_what_the_tables_always_carried():
    # the Parquet `units` metadata of the batch tables, as written before results were types
    # (so the outputs kept their bytes): an independent list, written down by hand
    assert R.units(R.NEWELL_TABLE) == {
        "tau_s": "s",
        "w_mps": "m/s",
        "delta_m": "m",
        "rmspe": "eq. 6 as printed",
        "w_low_mps": "m/s, 95 % profile-likelihood interval of w",
        "w_high_mps": "m/s",
        "m_eff": "effective number of independent spacing errors",
    }
    assert R.units(R.ROBUST_TABLE) == {
        "alpha": "1/s",
        "sigma": "1/sqrt(s)",
        "noise_s": "s",
        "dt_s": "s",
        "w_mps": "m/s",
    }
    assert R.units(R.WTT_TABLE) == {"time_s": "s", "tau_tilde_s": "s", "xi": "s/s"}
    assert R.units(R.CANONICAL_TABLE) == {"time_s": "s", "position_m": "m", "speed_mps": "m/s"}


def test_estimators_return_frozen_dataclasses_whose_fields_fill_their_table():
    xi = simulate_vasicek(0.5, 0.0, 0.03, 0.1, 2000, seed=4)
    tau = np.cumsum(xi) * 0.1
    assert isinstance(median_interval(xi, 20, seed=1), R.MedianInterval)
    cases = [
        (adf_test(xi), R.ADFTest, R.ADF_TABLE),
        (vasicek_mle(xi, 0.1), R.VasicekFit, R.VASICEK_TABLE),
        (integrated_ou_mle(tau, 0.1, smoothing_s=0.0), R.IntegratedOUFit, R.ROBUST_TABLE),
        (ljung_box_vasicek(xi, 0.1), R.LjungBoxTest, R.ADEQUACY_TABLE),
        (stationarity_agreement(xi), R.StationarityAgreement, R.ADEQUACY_TABLE),
    ]
    for res, cls, table in cases:
        assert type(res) is cls and dataclasses.is_dataclass(res)
        with pytest.raises(dataclasses.FrozenInstanceError):
            res.status = "changed"  # type: ignore[misc]  # - frozen: the assignment must fail
        assert res.status == "ok", (cls.__name__, res.status)
        rename = R.LJUNG_BOX_RENAME if cls is R.LjungBoxTest else None
        mine = set(R.row(res, rename))
        # every column the table takes from this class is a field of the result
        taken = {c.name for c in R.from_fields(cls, rename=rename)}
        assert taken <= mine and taken <= set(R.columns(table))


def test_layout_errors_are_caught_when_the_tables_are_built():
    with pytest.raises(ValueError, match="no field"):
        R.from_fields(R.ADFTest, "adf_stat_arch")
    with pytest.raises(ValueError, match="duplicate"):
        R.Table.of("x", R.from_fields(R.VasicekFit), R.from_fields(R.VasicekFit, "alpha"))
    # never a table column: the arrays, frames and parameter objects of a fit
    assert "profile" not in R.columns(R.WaveSpeedIdentification)
    assert not {"params", "std_profile", "history"} & set(R.columns(R.PlatoonFit))

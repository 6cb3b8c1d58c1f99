"""The bad-input corpus of wavetime.io: every case is generated in tmp_path.

Each bad case asserts the error type and that the message names the file, the line or
column, and what was expected (substring matches). The accepted cases at the end are the
deviations a reader tolerates (extra columns, BOM, CRLF, blank lines, short gaps, ...).
"""

from __future__ import annotations

import gzip
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from wavetime import io as wio
from wavetime.errors import WavetimeInputError

HEADER = "run,vehicle,time_s,position_m,speed_mps"


class H:
    """The conftest writers, bundled for the case builders."""

    def __init__(self, tmp: Path, platoon_rows, write_tidy, openacc_text, write_openacc):
        self.tmp, self.rows, self.tidy, self.oa_text, self.oa = (
            tmp,
            platoon_rows,
            write_tidy,
            openacc_text,
            write_openacc,
        )

    # tidy -----------------------------------------------------------------------------
    def tidy_rows(self, mutate: Callable[[list], list | None] | None = None, **kw) -> Path:
        """Two-vehicle 40 s platoon (vehicle 1 on lines 2-402, vehicle 2 on 403-803)."""
        rows = [list(r) for r in self.rows(n_vehicles=kw.pop("n_vehicles", 2), **kw)]
        if mutate is not None:
            rows = mutate(rows) or rows
        return self.tidy(self.tmp / "run.csv", rows)

    def text(self, name: str, text: str) -> Path:
        p = self.tmp / name
        p.write_text(text, encoding="utf-8")
        return p

    # pairs ----------------------------------------------------------------------------
    def pairs_lines(self, mutate: Callable[[list], list | None] | None = None, **kw) -> Path:
        """A Punzo pair file (frame, x_l, x_f, v_l, v_f, length) of 40 s, line k = row k."""
        rows = self.rows(n_vehicles=2, **kw)
        n = len(rows) // 2
        lines = [
            [
                f"{31993 + k}",
                f"{rows[k][3]:.5f}",
                f"{rows[n + k][3]:.5f}",
                f"{rows[k][4]:.5f}",
                f"{rows[n + k][4]:.5f}",
                "5.00000",
            ]
            for k in range(n)
        ]
        if mutate is not None:
            lines = mutate(lines) or lines
        return self.text("dataVehicle999.txt", "\n".join("\t".join(ln) for ln in lines) + "\n")

    # OpenACC --------------------------------------------------------------------------
    def openacc(self, name: str = "JRC-test_part1.csv", gz: bool = False, **kw) -> Path:
        """Synthetic OpenACC (3 vehicles, 40 s); data row k is on line 7 + k."""
        return self.oa(self.tmp / name, self.oa_text(**kw), gz=gz)


def _set(rows, i, col, value):
    rows[i][col] = value


def _ngsim_csv(rows=None, header=None) -> str:
    header = header or (
        "Vehicle_ID,Frame_ID,Total_Frames,Global_Time,Local_X,Local_Y,Global_X,Global_Y,"
        "v_Length,v_Width,v_Class,v_Vel,v_Acc,Lane_ID,Preceding,Following,Space_Hdwy,Time_Hdwy"
    )
    if rows is None:
        rows = [
            [
                7,
                100 + k,
                5,
                1118846980200 + 100 * k,
                6,
                100 + 5 * k,
                0,
                0,
                15,
                6,
                2,
                50,
                0,
                1,
                0,
                0,
                0,
                0,
            ]
            for k in range(5)
        ] + [
            [
                9,
                100 + k,
                5,
                1118846980200 + 100 * k,
                18,
                300 + 5 * k,
                0,
                0,
                15,
                6,
                2,
                50,
                0,
                5,
                0,
                0,
                0,
                0,
            ]
            for k in range(5)
        ]
    return header + "\n" + "\n".join(",".join(map(str, r)) for r in rows) + "\n"


def _swap_time(rows, a, b):
    rows[a][2], rows[b][2] = rows[b][2], rows[a][2]


# ----------------------------------------------------------------------------- the corpus
# id -> builder(h) returning (path, call); expected message substrings
CASES: dict[str, tuple[Callable, list[str]]] = {}


def case(name: str, *expected: str):
    def deco(fn):
        CASES[name] = (fn, list(expected))
        return fn

    return deco


# tidy: file-level
@case("tidy_missing_file", "file", "no such file")
def _(h):
    p = h.tmp / "nope.csv"
    return p, lambda: wio.read_tidy(p)


@case("tidy_empty_file", "file", "an empty file", "a header row (run,vehicle,time_s")
def _(h):
    p = h.text("run.csv", "")
    return p, lambda: wio.read_tidy(p)


@case("tidy_blank_lines_only", "an empty file")
def _(h):
    p = h.text("run.csv", "\n  \n\n")
    return p, lambda: wio.read_tidy(p)


@case("tidy_header_only", "line 1", "a header row only, no data rows", "data rows below the header")
def _(h):
    p = h.text("run.csv", HEADER + "\n")
    return p, lambda: wio.read_tidy(p)


@case(
    "tidy_semicolon_delimiter",
    "line 1",
    "the delimiter looks wrong",
    "';' into 5 fields",
    "comma-separated",
)
def _(h):
    p = h.text("run.csv", HEADER.replace(",", ";") + "\nr1;1;0.0;1.0;1.0\n")
    return p, lambda: wio.read_tidy(p)


@case("tidy_tab_delimiter", "line 1", "the delimiter looks wrong", "a tab")
def _(h):
    p = h.text("run.csv", HEADER.replace(",", "\t") + "\nr1\t1\t0.0\t1.0\t1.0\n")
    return p, lambda: wio.read_tidy(p)


@case("tidy_not_utf8", "line 2", "not UTF-8", "UTF-8 text")
def _(h):
    p = h.tmp / "run.csv"
    p.write_bytes((HEADER + "\ncaf").encode() + b"\xe9,1,0.0,1.0,1.0\n")
    return p, lambda: wio.read_tidy(p)


@case("tidy_utf16", "line 1", "a UTF-16 byte-order mark", "UTF-8 text")
def _(h):
    p = h.tmp / "run.csv"
    p.write_bytes((HEADER + "\n").encode("utf-16"))
    return p, lambda: wio.read_tidy(p)


@case("tidy_ragged_row", "line 7", "6 fields (the header/first row has 5)")
def _(h):
    p = h.tidy_rows()
    lines = p.read_text().splitlines()
    lines[6] = lines[6] + ",5"  # e.g. a decimal comma in a comma-separated file
    p.write_text("\n".join(lines) + "\n")
    return p, lambda: wio.read_tidy(p)


# tidy: columns
@case(
    "tidy_missing_column",
    "column 'speed_mps'",
    "no column 'speed_mps'",
    "a column named 'speed_mps'",
)
def _(h):
    p = h.text("run.csv", "run,vehicle,time_s,position_m\nr1,1,0.0,1.0\n")
    return p, lambda: wio.read_tidy(p)


@case("tidy_misspelt_column", "column 'speed_mps'", "closest header column 'sped_mps' (misspelt?)")
def _(h):
    p = h.text("run.csv", "run,vehicle,time_s,position_m,sped_mps\nr1,1,0.0,1.0,1.0\n")
    return p, lambda: wio.read_tidy(p)


@case("tidy_column_case", "column 'time_s'", "closest header column 'Time_s'")
def _(h):
    p = h.text("run.csv", "run,vehicle,Time_s,position_m,speed_mps\nr1,1,0.0,1.0,1.0\n")
    return p, lambda: wio.read_tidy(p)


@case(
    "tidy_duplicate_column", "column 'speed_mps'", "the column name twice", "each column name once"
)
def _(h):
    p = h.text("run.csv", HEADER + ",speed_mps\nr1,1,0.0,1.0,1.0,1.0\n")
    return p, lambda: wio.read_tidy(p)


# tidy: cells
@case("tidy_non_numeric", "line 7", "column 'position_m'", "non-numeric value 'abc'", "a number")
def _(h):
    p = h.tidy_rows(lambda r: _set(r, 5, 3, "abc"))
    return p, lambda: wio.read_tidy(p)


@case("tidy_empty_cell", "line 7", "column 'position_m'", "an empty cell or NaN", "a finite number")
def _(h):
    p = h.tidy_rows(lambda r: _set(r, 5, 3, ""))
    return p, lambda: wio.read_tidy(p)


@case("tidy_nan_text", "line 7", "column 'speed_mps'", "an empty cell or NaN")
def _(h):
    p = h.tidy_rows(lambda r: _set(r, 5, 4, "nan"))
    return p, lambda: wio.read_tidy(p)


@case("tidy_inf", "line 9", "column 'time_s'", "an infinite value")
def _(h):
    p = h.tidy_rows(lambda r: _set(r, 7, 2, "inf"))
    return p, lambda: wio.read_tidy(p)


@case(
    "tidy_blank_line_keeps_line_numbers", "line 8", "column 'position_m'", "non-numeric value 'x'"
)
def _(h):
    p = h.tidy_rows(lambda r: _set(r, 5, 3, "x"))
    lines = p.read_text().splitlines()
    lines.insert(2, "")  # blank line 3 is skipped; the bad row moves to line 8
    p.write_text("\n".join(lines) + "\n")
    return p, lambda: wio.read_tidy(p)


@case("tidy_empty_run_name", "line 2", "column 'run'", "an empty run name")
def _(h):
    p = h.tidy_rows(lambda r: _set(r, 0, 0, ""))
    return p, lambda: wio.read_tidy(p)


@case("tidy_two_runs", "line 403", "column 'run'", "a second run 'r2'", "one run per file")
def _(h):
    p = h.tidy_rows(lambda r: [["r2" if x[1] == 2 else x[0]] + x[1:] for x in r])
    return p, lambda: wio.read_tidy(p)


@case(
    "tidy_vehicle_not_integer",
    "line 2",
    "column 'vehicle'",
    "vehicle 1.5",
    "an integer platoon position",
)
def _(h):
    p = h.tidy_rows(lambda r: _set(r, 0, 1, 1.5))
    return p, lambda: wio.read_tidy(p)


@case("tidy_vehicle_zero", "line 403", "vehicle 0", "an integer platoon position >= 1")
def _(h):
    p = h.tidy_rows(lambda r: [[x[0], 0 if x[1] == 2 else x[1]] + x[2:] for x in r])
    return p, lambda: wio.read_tidy(p)


@case("tidy_one_vehicle", "column 'vehicle'", "only 1 vehicle(s) (1)", "min_vehicles = 2")
def _(h):
    p = h.tidy_rows(n_vehicles=1)
    return p, lambda: wio.read_tidy(p)


@case("tidy_vehicle_hole", "column 'vehicle'", "vehicles [1, 3]", "1..2 without holes")
def _(h):
    p = h.tidy_rows(lambda r: [[x[0], 3 if x[1] == 2 else x[1]] + x[2:] for x in r])
    return p, lambda: wio.read_tidy(p)


@case(
    "tidy_negative_speed",
    "line 7",
    "vehicle 1",
    "time_s 0.5",
    "column 'speed_mps'",
    "a negative speed -1 m/s",
    "speed >= 0",
)
def _(h):
    p = h.tidy_rows(lambda r: _set(r, 5, 4, -1.0))
    return p, lambda: wio.read_tidy(p)


@case(
    "tidy_speed_too_high", "line 7", "speed 90 m/s", "max_speed_mps = 70 m/s (is it km/h or ft/s?)"
)
def _(h):
    p = h.tidy_rows(lambda r: _set(r, 5, 4, 90.0))
    return p, lambda: wio.read_tidy(p)


# tidy: time grid
@case(
    "tidy_duplicate_timestamp",
    "line 7",
    "vehicle 1",
    "a duplicate timestamp 0.4 s (also on line 6)",
    "one sample per vehicle and time step",
)
def _(h):
    p = h.tidy_rows(lambda r: _set(r, 5, 2, r[4][2]))
    return p, lambda: wio.read_tidy(p)


@case(
    "tidy_time_backwards",
    "line 8",
    "time going backwards: 0.5 s after 0.6 s (line 7)",
    "time_s increasing",
)
def _(h):
    p = h.tidy_rows(lambda r: _swap_time(r, 5, 6))
    return p, lambda: wio.read_tidy(p)


@case("tidy_sampling_0_2", "column 'time_s', vehicle 1", "a sampling step of 0.2 s", "dt_s = 0.1 s")
def _(h):
    p = h.tidy_rows(dt=0.2)
    return p, lambda: wio.read_tidy(p)


@case(
    "tidy_sampling_0_04", "column 'time_s', vehicle 1", "a sampling step of 0.04 s", "dt_s = 0.1 s"
)
def _(h):
    p = h.tidy_rows(dt=0.04)
    return p, lambda: wio.read_tidy(p)


@case(
    "tidy_step_not_multiple",
    "line 7",
    "a step of 0.15 s from time_s 0.4 (line 6)",
    "a whole multiple of dt_s = 0.1 s",
)
def _(h):
    p = h.tidy_rows(lambda r: _set(r, 5, 2, 0.55))
    return p, lambda: wio.read_tidy(p)


@case(
    "tidy_gap_too_long",
    "line 102",
    "vehicle 1",
    "a gap of 1.6 s (15 missing samples) after time_s 9.9 (line 101)",
    "max_gap_s = 1 s",
)
def _(h):
    p = h.tidy_rows(lambda r: r[:100] + r[115:])
    return p, lambda: wio.read_tidy(p)


@case("tidy_phase_offset", "line 403", "vehicle 2", "off the run's grid 0 + k * 0.1 s by +0.05 s")
def _(h):
    p = h.tidy_rows(lambda r: [x[:2] + [x[2] + (0.05 if x[1] == 2 else 0.0)] + x[3:] for x in r])
    return p, lambda: wio.read_tidy(p)


@case(
    "tidy_grids_differ",
    "column 'time_s'",
    "vehicle 2 spans time_s 1 to 40 s but vehicle 1 spans 0 to 40 s",
    "the same time grid",
)
def _(h):
    p = h.tidy_rows(lambda r: [x for x in r if not (x[1] == 2 and x[2] < 0.95)])
    return p, lambda: wio.read_tidy(p)


@case("tidy_too_short", "column 'time_s'", "a run of 10 s (101 samples)", "min_duration_s = 30 s")
def _(h):
    p = h.tidy_rows(duration_s=10.0)
    return p, lambda: wio.read_tidy(p)


# tidy: platoon geometry
@case(
    "tidy_follower_ahead",
    "run 'r1', vehicles 1 -> 2, time_s 5, line 453",
    "follower (vehicle 2) position_m",
    ">= leader (vehicle 1)",
    "every follower behind its leader",
)
def _(h):
    p = h.tidy_rows(lambda r: _set(r, 401 + 50, 3, r[50][3] + 1.0))
    return p, lambda: wio.read_tidy(p)


@case(
    "tidy_platoon_reversed",
    "vehicles 1 -> 2, time_s 0, line 2",
    "at 401 of 401 samples",
    "is the platoon order reversed, or do positions decrease along the road?",
)
def _(h):
    p = h.tidy_rows(lambda r: [[x[0], 3 - x[1]] + x[2:] for x in r])
    return p, lambda: wio.read_tidy(p)


# pairs
@case("pairs_empty", "file", "an empty file", "6 whitespace-separated columns")
def _(h):
    p = h.text("dataVehicle999.txt", "")
    return p, lambda: wio.read_pairs(p)


@case(
    "pairs_five_columns",
    "line 1",
    "5 fields",
    "6 whitespace-separated columns: frame, leader position",
)
def _(h):
    p = h.pairs_lines(lambda ls: [ln[:5] for ln in ls])
    return p, lambda: wio.read_pairs(p)


@case(
    "pairs_comma_delimiter",
    "line 1",
    "the delimiter looks wrong (the line splits on ',' into 6 fields)",
    "6 whitespace-separated",
)
def _(h):
    p = h.pairs_lines()
    p.write_text(p.read_text().replace("\t", ","))
    return p, lambda: wio.read_pairs(p)


@case("pairs_header_row", "line 1", "column 1 (frame)", "non-numeric value 'frame'")
def _(h):
    p = h.pairs_lines(lambda ls: [["frame", "xl", "xf", "vl", "vf", "len"]] + ls)
    return p, lambda: wio.read_pairs(p)


@case("pairs_non_numeric", "line 5", "column 3 (follower position)", "non-numeric value 'x'")
def _(h):
    p = h.pairs_lines(lambda ls: _set(ls, 4, 2, "x"))
    return p, lambda: wio.read_pairs(p)


@case("pairs_decimal_comma", "line 5", "column 4 (leader speed)", "(decimal comma? use '.')")
def _(h):
    p = h.pairs_lines(lambda ls: _set(ls, 4, 3, "15,2"))
    return p, lambda: wio.read_pairs(p)


@case(
    "pairs_short_row",
    "line 5",
    "column 6 (leader length)",
    "an empty cell or NaN",
    "6 fields on every line",
)
def _(h):
    p = h.pairs_lines(lambda ls: _set(ls, 4, 5, ""))
    return p, lambda: wio.read_pairs(p)


@case("pairs_long_row", "line 5", "7 fields (the header/first row has 6)")
def _(h):
    p = h.pairs_lines(lambda ls: ls[4].append("1.0"))
    return p, lambda: wio.read_pairs(p)


@case("pairs_nan", "line 9", "column 5 (follower speed)", "an empty cell or NaN")
def _(h):
    p = h.pairs_lines(lambda ls: _set(ls, 8, 4, "NaN"))
    return p, lambda: wio.read_pairs(p)


@case(
    "pairs_duplicate_frame", "line 11", "vehicle 1", "a duplicate timestamp 0.9 s (also on line 10)"
)
def _(h):
    p = h.pairs_lines(lambda ls: _set(ls, 10, 0, ls[9][0]))
    return p, lambda: wio.read_pairs(p)


@case(
    "pairs_frames_in_seconds",
    "line 1, column 1 (frame)",
    "a median step of 0.1, which is dt_s: column 1 looks like a time in seconds",
    "time_column: frame (set it to seconds or auto)",
)
def _(h):
    # AstaZero-style pair files carry time in seconds in column 1; forcing frames is refused
    p = h.pairs_lines(lambda ls: [[f"{k * 0.1:.1f}"] + ln[1:] for k, ln in enumerate(ls)])
    return p, lambda: wio.read_pairs(p, time_column="frame")


@case(
    "pairs_column1_neither_frame_nor_seconds",
    "line 1, column 1 (frame or time)",
    "a median step of 0.2 in column 1: neither 1",
    "set dt_s: 0.2",
)
def _(h):
    # a step of 0.2 is neither a frame index nor dt_s: the hint names the one setting that
    # reads it (dt_s: 0.2, then column 1 is time in seconds at dt_s)
    p = h.pairs_lines(lambda ls: [[f"{k * 0.2:.1f}"] + ln[1:] for k, ln in enumerate(ls)])
    return p, lambda: wio.read_pairs(p)


@case(
    "pairs_follower_ahead",
    "run 'dataVehicle999', vehicles 1 -> 2, time_s 2, line 21",
    "follower (vehicle 2)",
)
def _(h):
    p = h.pairs_lines(lambda ls: _set(ls, 20, 2, ls[20][1]))
    return p, lambda: wio.read_pairs(p)


@case("pairs_negative_speed", "line 31", "vehicle 2", "column 'speed_mps'", "a negative speed")
def _(h):
    p = h.pairs_lines(lambda ls: _set(ls, 30, 4, "-0.60000"))
    return p, lambda: wio.read_pairs(p)


# OpenACC
@case("openacc_no_header", "lines 1-11", "no header row starting with 'Time'", "OpenACC layout")
def _(h):
    p = h.text("x.csv", "Date,1,1,2019\nfoo,bar\n1,2\n")
    return p, lambda: wio.read_openacc(p)


@case(
    "openacc_semicolons",
    "line 6",
    "separated by ';'",
    "the delimiter looks wrong",
    "comma-separated",
)
def _(h):
    text = h.oa_text().splitlines()
    text[5] = text[5].replace(",", ";")
    p = h.text("x.csv", "\n".join(text) + "\n")
    return p, lambda: wio.read_openacc(p)


@case("openacc_header_only", "line 6", "a header row only, no data rows")
def _(h):
    p = h.text("x.csv", "\n".join(h.oa_text().splitlines()[:6]) + "\n")
    return p, lambda: wio.read_openacc(p)


@case(
    "openacc_no_speed_columns",
    "line 6 (header)",
    "no Speed<i> column (closest: 'Sped1')",
    "Speed1, Speed2",
)
def _(h):
    text = h.oa_text().splitlines()
    text[5] = text[5].replace("Speed", "Sped")
    p = h.text("x.csv", "\n".join(text) + "\n")
    return p, lambda: wio.read_openacc(p)


@case(
    "openacc_missing_en_columns",
    "columns of vehicle 3",
    "Speed3 but no column(s) E3, N3",
    "Speed3, E3 and N3",
)
def _(h):
    p = h.openacc(drop_columns=("E3", "N3", "Lat3", "Lon3"))  # lat/lon alone would do
    return p, lambda: wio.read_openacc(p)


@case(
    "openacc_vehicle_missing_in_middle",
    "columns Speed<i>",
    "vehicles [1, 2, 4] (no columns for vehicle(s) [3]",
    "vehicles=[1, 2] or vehicles=[4]",
)
def _(h):
    cols = ("Speed3", "Lat3", "Lon3", "Alt3", "E3", "N3", "IVS3")
    p = h.openacc(n_vehicles=4, drop_columns=cols)
    return p, lambda: wio.read_openacc(p)


@case(
    "openacc_vehicles_not_contiguous",
    "argument 'vehicles'",
    "[1, 3]",
    "consecutive platoon positions",
)
def _(h):
    p = h.openacc()
    return p, lambda: wio.read_openacc(p, vehicles=[1, 3])


@case(
    "openacc_vehicles_unknown",
    "argument 'vehicles'",
    "vehicle(s) [4] with no Speed<i> column",
    "among [1, 2, 3]",
)
def _(h):
    p = h.openacc()
    return p, lambda: wio.read_openacc(p, vehicles=[3, 4])


@case(
    "openacc_latlon_in_degrees",
    "line 7, column 'Lat1'",
    "look like degrees",
    "radians, as the OpenACC documentation specifies",
    "latlon_unit='deg'",
)
def _(h):
    p = h.openacc(degrees=True)
    return p, lambda: wio.read_openacc(p)


@case(
    "openacc_bad_latlon_unit",
    "argument 'latlon_unit'",
    "'grad'",
    "'rad' (OpenACC documentation) or 'deg'",
)
def _(h):
    p = h.openacc()
    return p, lambda: wio.read_openacc(p, latlon_unit="grad")


@case("openacc_bad_position_method", "argument 'position_method'", "'gps'", "'path' or 'speed'")
def _(h):
    p = h.openacc()
    return p, lambda: wio.read_openacc(p, position_method="gps")


@case("openacc_non_numeric", "line 17, column 'E2'", "non-numeric value 'x'")
def _(h):
    text = h.oa_text().splitlines()
    names = text[5].split(",")
    cells = text[16].split(",")
    cells[names.index("E2")] = "x"
    text[16] = ",".join(cells)
    p = h.text("x.csv", "\n".join(text) + "\n")
    return p, lambda: wio.read_openacc(p)


@case("openacc_inf", "line 17, column 'Speed1'", "an infinite value (inf)")
def _(h):
    p = h.openacc(edit=lambda c: c["Speed1"].__setitem__(10, np.inf))
    return p, lambda: wio.read_openacc(p)


@case(
    "openacc_time_backwards",
    "line 17, column 'Time'",
    "time going backwards: 1000.8 s after 1000.9 s (line 16)",
)
def _(h):
    p = h.openacc(edit=lambda c: c["Time"].__setitem__(10, 1000.8))
    return p, lambda: wio.read_openacc(p)


@case(
    "openacc_duplicate_time",
    "line 17, column 'Time'",
    "a duplicate timestamp 1000.9 s (also on line 16)",
)
def _(h):
    p = h.openacc(edit=lambda c: c["Time"].__setitem__(10, 1000.9))
    return p, lambda: wio.read_openacc(p)


@case(
    "openacc_sampling_0_2", "column 'time_s', vehicle 1", "a sampling step of 0.2 s", "dt_s = 0.1 s"
)
def _(h):
    p = h.openacc(edit=lambda c: c.__setitem__("Time", 1000.0 + 2 * (c["Time"] - 1000.0)))
    return p, lambda: wio.read_openacc(p)


@case(
    "openacc_negative_speed",
    "line 17",
    "vehicle 2",
    "column 'speed_mps'",
    "a negative speed -1 m/s",
)
def _(h):
    p = h.openacc(edit=lambda c: c["Speed2"].__setitem__(10, -1.0))
    return p, lambda: wio.read_openacc(p)


@case(
    "openacc_speed_gap_too_long",
    "line 127",
    "vehicle 2",
    "a gap of 2.1 s (20 missing samples)",
    "max_gap_s = 1 s",
)
def _(h):
    p = h.openacc(edit=lambda c: c["Speed2"].__setitem__(slice(100, 120), np.nan))
    return p, lambda: wio.read_openacc(p)


@case(
    "openacc_position_gap_too_long",
    "lines 107-176, columns E2, N2",
    "7.1 s without a usable position for vehicle 2 (no E/N);",
    "max_position_gap_s = 5 s",
)
def _(h):
    def hole(c):
        c["E2"][100:170] = np.nan
        c["N2"][100:170] = np.nan

    p = h.openacc(edit=hole)
    return p, lambda: wio.read_openacc(p)


@case(
    "openacc_fixes_off_path",
    "columns E2, N2",
    "fixes more than 10 m from the path",
    "max_position_gap_s = 5 s",
)
def _(h):
    def off(c):
        c["E2"][100:170] += 20.0 * np.sin(0.5)  # 20 m sideways for 7 s
        c["N2"][100:170] -= 20.0 * np.cos(0.5)

    p = h.openacc(edit=off)
    return p, lambda: wio.read_openacc(p)


@case(
    "openacc_position_jump",
    "columns E3, N3, Speed3",
    "a position jump",
    "vehicle 3 moves 30 m",
    "max_jump_m = 10 m",
)
def _(h):
    def jump(c):
        c["E3"][200:] -= 30.0 * np.cos(0.5)
        c["N3"][200:] -= 30.0 * np.sin(0.5)

    p = h.openacc(edit=jump)
    return p, lambda: wio.read_openacc(p)


@case(
    "openacc_corrupt_gzip", "gzip stream", "a corrupt or truncated gzip file", "a valid gzip file"
)
def _(h):
    p = h.tmp / "x.csv.gz"
    p.write_bytes(gzip.compress(h.oa_text().encode())[:500])
    return p, lambda: wio.read_openacc(p)


@case("openacc_bad_metadata", "metadata row 'Number_of_vehicles'", "'five'", "an integer")
def _(h):
    text = h.oa_text().splitlines()
    text[2] = "Number_of_vehicles,five"
    p = h.text("x.csv", "\n".join(text) + "\n")
    return p, lambda: wio.openacc_metadata(p)


@case(
    "openacc_ivs_check_wrong_table",
    "column 'Speed1'",
    "no alignment with vehicle 1's speed_mps",
    "read from this file",
)
def _(h):
    p = h.openacc()
    other = h.openacc(name="other.csv", speed_mps=12.0)
    df = wio.read_openacc(other)
    return p, lambda: wio.openacc_ivs_check(p, df)


@case(
    "openacc_ivs_check_more_suffixes_than_vehicles",
    "argument 'vehicles'",
    "[1, 2, 3, 4]",
    "one file suffix per canonical vehicle [1, 2, 3]",
)
def _(h):
    # 3 canonical vehicles but 4 suffixes: an error, not a silently dropped suffix
    p = h.openacc()
    df = wio.read_openacc(p)
    return p, lambda: wio.openacc_ivs_check(p, df, vehicles=[1, 2, 3, 4])


# NGSIM
@case("ngsim_empty", "file", "an empty file", "Vehicle_ID, Frame_ID, Local_Y, v_Vel, Lane_ID")
def _(h):
    p = h.text("trajectories.csv", "")
    return p, lambda: wio.read_ngsim(p)


@case("ngsim_header_only", "line 1", "a header row only")
def _(h):
    p = h.text("trajectories.csv", _ngsim_csv(rows=[]))
    return p, lambda: wio.read_ngsim(p)


@case("ngsim_missing_column", "column 'Local_Y'", "no such column; closest header column 'Local_X'")
def _(h):
    text = _ngsim_csv().replace("Local_Y", "Height")
    p = h.text("trajectories.csv", text)
    return p, lambda: wio.read_ngsim(p)


@case("ngsim_misspelt_column", "column 'Lane_ID'", "closest header column 'Lane_IDD' (misspelt?)")
def _(h):
    p = h.text("trajectories.csv", _ngsim_csv().replace("Lane_ID", "Lane_IDD"))
    return p, lambda: wio.read_ngsim(p)


@case("ngsim_semicolons", "line 1", "the delimiter looks wrong (';')")
def _(h):
    p = h.text("trajectories.csv", _ngsim_csv().replace(",", ";"))
    return p, lambda: wio.read_ngsim(p)


@case("ngsim_non_numeric", "line 4", "column 'v_Vel'", "non-numeric value 'fast'")
def _(h):
    lines = _ngsim_csv().splitlines()
    cells = lines[3].split(",")
    cells[11] = "fast"
    lines[3] = ",".join(cells)
    p = h.text("trajectories.csv", "\n".join(lines) + "\n")
    return p, lambda: wio.read_ngsim(p)


@case("ngsim_nan", "line 3", "column 'Local_Y'", "an empty cell or NaN")
def _(h):
    lines = _ngsim_csv().splitlines()
    cells = lines[2].split(",")
    cells[5] = ""
    lines[2] = ",".join(cells)
    p = h.text("trajectories.csv", "\n".join(lines) + "\n")
    return p, lambda: wio.read_ngsim(p)


@case("ngsim_frame_not_integer", "line 2", "column 'Frame_ID'", "100.5", "an integer")
def _(h):
    p = h.text("trajectories.csv", _ngsim_csv().replace("\n7,100,", "\n7,100.5,", 1))
    return p, lambda: wio.read_ngsim(p)


@case("ngsim_negative_speed", "line 2", "column 'v_Vel'", "a negative speed -3 ft/s", "v_Vel >= 0")
def _(h):
    lines = _ngsim_csv().splitlines()
    cells = lines[1].split(",")
    cells[11] = "-3"
    lines[1] = ",".join(cells)
    p = h.text("trajectories.csv", "\n".join(lines) + "\n")
    return p, lambda: wio.read_ngsim(p)


@case("ngsim_too_fast", "line 2", "300 ft/s", "v_Vel <= 229.7 ft/s (max_speed_mps = 70 m/s)")
def _(h):
    lines = _ngsim_csv().splitlines()
    cells = lines[1].split(",")
    cells[11] = "300"
    lines[1] = ",".join(cells)
    p = h.text("trajectories.csv", "\n".join(lines) + "\n")
    return p, lambda: wio.read_ngsim(p)


@case(
    "ngsim_conflicting_duplicate",
    "line 12",
    "vehicle 7 at frame 100 again, with other values (first on line 2)",
    "one row per vehicle and frame",
)
def _(h):
    text = _ngsim_csv() + "7,100,5,1118846980200,6,999,0,0,15,6,2,50,0,1,0,0,0,0\n"
    p = h.text("trajectories.csv", text)
    return p, lambda: wio.read_ngsim(p)


@case(
    "ngsim_lane_absent",
    "column 'Lane_ID'",
    "no rows in lane(s) [9] (lanes present: [1, 5])",
    "rows in lanes [1, 9]",
)
def _(h):
    p = h.text("trajectories.csv", _ngsim_csv())
    return p, lambda: wio.read_ngsim(p, lanes=[1, 9])


@case(
    "ngsim_several_locations",
    "column 'Location'",
    "several locations ['i-80', 'us-101']",
    "one location per file",
)
def _(h):
    text = _ngsim_csv()
    lines = text.splitlines()
    lines[0] += ",Location"
    lines[1:] = [ln + (",us-101" if k < 5 else ",i-80") for k, ln in enumerate(lines[1:])]
    p = h.text("trajectories.csv", "\n".join(lines) + "\n")
    return p, lambda: wio.read_ngsim(p)


@case(
    "ngsim_headerless_too_few_fields",
    "line 1",
    "6 fields without a header",
    "the 18 classic NGSIM columns",
)
def _(h):
    p = h.text("trajectories.txt", "7 100 5 1118846980200 6 100\n")
    return p, lambda: wio.read_ngsim(p)


# dispatcher and limits
@case("dispatch_unknown_format", "format", "'csv'", "one of ['openacc', 'pairs', 'tidy']")
def _(h):
    p = h.tidy_rows()
    return p, lambda: wio.read_trajectories(p, "csv")


@case(
    "dispatch_unknown_option",
    "format 'tidy' options",
    "unknown option(s) ['vehicles']",
    "options: split_at_jumps",
)
def _(h):
    p = h.tidy_rows()
    return p, lambda: wio.read_trajectories(p, "tidy", vehicles=[1, 2])


@pytest.mark.parametrize("name", sorted(CASES))
def test_bad_input(name, tmp_path, platoon_rows, write_tidy, openacc_text, write_openacc):
    build, expected = CASES[name]
    path, call = build(H(tmp_path, platoon_rows, write_tidy, openacc_text, write_openacc))
    with pytest.raises(WavetimeInputError) as exc:
        call()
    msg = str(exc.value)
    assert msg.startswith(f"{path}: "), msg
    for part in expected:
        assert part in msg, f"{part!r} not in {msg!r}"
    assert "; expected " in msg


@pytest.mark.parametrize(
    "kwargs, field",
    [
        ({"dt_s": 0.0}, "dt_s"),
        ({"max_gap_s": -1.0}, "max_gap_s"),
        ({"dt_tol_s": 0.06}, "dt_tol_s"),
        ({"min_vehicles": 1.5}, "min_vehicles"),
        ({"max_speed_mps": "70"}, "max_speed_mps"),
    ],
)
def test_reader_limits_reject_bad_values(kwargs, field):
    with pytest.raises(
        WavetimeInputError, match=rf"^ReaderLimits: field '{field}': found .*; expected "
    ):
        wio.ReaderLimits(**kwargs)


def test_validate_canonical_needs_a_dataframe_with_rows():
    with pytest.raises(TypeError):
        wio.validate_canonical([1, 2], "src")
    with pytest.raises(WavetimeInputError, match=r"^src: data: found no data rows"):
        wio.validate_canonical(pd.DataFrame(columns=list(wio.CANONICAL_COLUMNS)), "src")


# ----------------------------------------------------------------------------- accepted
def test_tidy_accepts_extra_columns_bom_crlf_and_blank_lines(tmp_path, platoon_rows):
    rows = platoon_rows()
    lines = ["note,run,vehicle,time_s,position_m,speed_mps,_source_line"]
    lines += [f"ok,{r},{v},{t!r},{x!r},{s!r},99" for r, v, t, x, s in rows]
    lines.insert(5, "")
    p = tmp_path / "mine.csv"
    p.write_bytes(b"\xef\xbb\xbf" + "\r\n".join(lines).encode() + b"\r\n")
    df = wio.read_tidy(p)
    assert tuple(df.columns) == wio.CANONICAL_COLUMNS
    expected = pd.DataFrame(rows, columns=list(wio.CANONICAL_COLUMNS))
    pd.testing.assert_frame_equal(df, expected.astype({"run": str}), check_dtype=False)


def test_tidy_short_gap_is_filled_linearly(tmp_path, platoon_rows, write_tidy):
    rows = platoon_rows()
    kept = rows[:100] + rows[105:]  # vehicle 1 loses 5 samples: a 0.6 s step
    df = wio.read_tidy(write_tidy(tmp_path / "gap.csv", kept))
    assert df.attrs["filled_samples"] == 5
    lead = df[df["vehicle"] == 1].reset_index(drop=True)
    x99, x105 = rows[99][3], rows[105][3]
    np.testing.assert_allclose(
        lead["position_m"].iloc[100:105],
        x99 + (x105 - x99) * np.arange(1, 6) / 6,
        rtol=0,
        atol=1e-9,
    )
    assert len(lead) == 401


def test_gap_limit_and_spacing_tolerance_are_configurable(tmp_path, platoon_rows, write_tidy):
    rows = [list(r) for r in platoon_rows()]
    rows = rows[:100] + rows[115:]  # a 1.6 s gap: an error with the default max_gap_s
    rows[401 + 50 - 15][3] = rows[50][3] + 0.2  # follower 0.2 m ahead at one sample
    p = write_tidy(tmp_path / "lenient.csv", rows)
    # that sample is also a 20 m jump there and back against the speeds: relax those too
    limits = wio.ReaderLimits(
        max_gap_s=2.0, spacing_tol_m=0.5, max_step_error_m=25.0, max_backward_m=25.0
    )
    df = wio.read_tidy(p, limits)
    assert df.attrs["filled_samples"] == 15


def test_pairs_accepts_spaces_tabs_and_leading_blank_lines(tmp_path, platoon_rows):
    rows = platoon_rows(n_vehicles=2)
    n = len(rows) // 2
    body = "\n".join(
        f"  {k}   {rows[k][3]!r}\t{rows[n + k][3]!r} {rows[k][4]!r}  {rows[n + k][4]!r}\t5"
        for k in range(n)
    )
    p = tmp_path / "dataVehicle1.txt.gz"
    p.write_bytes(gzip.compress(("\n\n" + body + "\n\n").encode()))
    df = wio.read_pairs(p)
    assert df["run"].iloc[0] == "dataVehicle1" and len(df) == 2 * n


def test_openacc_accepts_gzip_and_plain_alike(tmp_path, openacc_text, write_openacc):
    text = openacc_text()
    a = wio.read_openacc(write_openacc(tmp_path / "run_a.csv", text))
    b = wio.read_openacc(write_openacc(tmp_path / "run_a.csv.gz", text, gz=True))
    pd.testing.assert_frame_equal(a, b)

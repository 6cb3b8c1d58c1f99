"""Benchmark the readers on every shipped raw file, and print the OpenACC IVS check.

Usage::

    python benchmarks/bench_io.py [--repeat R]

* Hefei pairs (``read_pairs``), all 10 files.
* OpenACC (``read_openacc``), every shipped Vicolungo and ZalaZone file, with both
  position methods; ZalaZone is read with ``latlon_unit="deg"`` (its Lat/Lon are degrees).
  A file the reader rejects is reported with its one-line message (``JRC-VC_260219_part3``
  and, with the default ``max_jump_m``, ``JRC-VC_280219_part3``), then read again with
  ``max_jump_m=80`` where that is the reason.
* For each OpenACC file read: the IVS check (``openacc_ivs_check``): median offset, std
  and max abs deviation of ``spacing - IVS - offset`` over the pairs.

Times are wall-clock best-of-``R`` on the machine as it is (other jobs disturb them).
"""

from __future__ import annotations

import argparse
import functools
import time
from pathlib import Path

from wavetime import io as wio
from wavetime.errors import WavetimeInputError

ROOT = Path(__file__).resolve().parents[1]
RAW = ROOT / "data" / "raw"


def _best(fn, repeat: int) -> tuple[float, object]:
    best, out = float("inf"), None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()

    hefei = sorted((RAW / "hefei").glob("dataVehicle*.txt"))
    sec, _ = _best(lambda: [wio.read_pairs(f) for f in hefei], args.repeat)
    print(f"hefei pairs: {len(hefei)} files in {sec:.3f} s")

    files = sorted((RAW / "openacc").glob("*/*.csv.gz"))
    total = 0.0
    for f in files:
        opts = {"latlon_unit": "deg"} if f.parent.name == "ZalaZone" else {}
        for method in ("path", "speed"):
            label = f"{f.parent.name}/{f.name} [{method}]"
            try:
                read = functools.partial(wio.read_openacc, f, position_method=method, **opts)
                sec, df = _best(read, args.repeat)
            except WavetimeInputError as exc:
                print(f"{label}: rejected: {str(exc).replace(str(f), f.name)}")
                if "max_jump_m" not in str(exc):
                    continue
                read = functools.partial(
                    wio.read_openacc, f, position_method=method, **opts, max_jump_m=80.0
                )
                sec, df = _best(read, args.repeat)
                label += " max_jump_m=80"
            total += sec
            ivs = wio.openacc_ivs_check(f, df)
            print(
                f"{label}: {df['vehicle'].nunique()} vehicles x {df['time_s'].nunique()} samples "
                f"in {sec:.3f} s; IVS offset {ivs['median_offset_m'].min():.2f}..."
                f"{ivs['median_offset_m'].max():.2f} m, std {ivs['std_dev_m'].min():.3f}..."
                f"{ivs['std_dev_m'].max():.3f} m, max |dev| {ivs['max_abs_dev_m'].max():.2f} m"
            )
    print(f"openacc: total {total:.2f} s for the files read")


if __name__ == "__main__":
    main()

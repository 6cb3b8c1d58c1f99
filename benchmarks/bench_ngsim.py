"""Benchmark reading + pairing synthetic NGSIM files of 10^3 and 10^4 pairs.

Usage::

    python benchmarks/bench_ngsim.py [--pairs 1000 10000] [--keep DIR]

For each size a synthetic NGSIM section (:func:`wavetime.synthetic_ngsim.synthetic_ngsim`,
3 lanes, Newell's rule, one cut-in per ~22 pairs, sized so that at least ``n``
pairs last 30 s or more) is written as a classic NGSIM CSV; then a
fresh Python process times :func:`wavetime.io.read_ngsim_tracks` and
:func:`wavetime.io.pairs_from_tracks` (``min_duration_s = 30``), gathers every kept piece's
canonical table one at a time (as the ingest job, :func:`wavetime.pipeline.batch.split_file`)
and reports its peak resident set size (``VmHWM``, the whole process: interpreter, the
imports of the ingest job, file parse, pairing and the run tables), also as it stood after
the imports, the read and the pairing (which step sets the peak). Times are wall clock on the
machine as it is.
"""

from __future__ import annotations

import argparse
import json
import math
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def _peak_rss_mib() -> float:
    """This process's peak RSS: ``VmHWM`` (Linux; unlike ``ru_maxrss`` it is not inherited
    from the parent across fork + exec), else ``ru_maxrss``."""
    try:
        with open("/proc/self/status") as fh:
            for line in fh:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1]) / 1024
    except OSError:
        pass
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def _child(path: str) -> None:
    from wavetime import io as wio
    from wavetime.pipeline import batch  # noqa: F401 - what the ingest job imports

    hwm = {"imports": _peak_rss_mib()}
    t0 = time.perf_counter()
    tracks = wio.read_ngsim_tracks(path)
    t1 = time.perf_counter()
    hwm["read"] = _peak_rss_mib()  # the peak so far (VmHWM only grows)
    res = wio.pairs_from_tracks(tracks, min_duration_s=30.0)
    t2 = time.perf_counter()
    hwm["pair"] = _peak_rss_mib()
    n_track_rows = len(tracks)
    del tracks
    # what the ingest job does next (wavetime.pipeline.batch.split_file): one canonical
    # table per kept piece, gathered from the track arrays (never all pieces at once)
    n_rows = sum(len(t) for _, t in res.runs())
    t3 = time.perf_counter()
    rss = _peak_rss_mib()
    print(
        json.dumps(
            {
                "rows": n_track_rows,
                "read_s": t1 - t0,
                "pair_s": t2 - t1,
                "runs_s": t3 - t2,
                "peak_rss_mib": rss,
                "peak_after_mib": hwm,
                "canonical_rows": n_rows,
                **res.summary,
            }
        )
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--pairs", type=int, nargs="+", default=[1000, 10000])
    ap.add_argument("--keep", type=Path, default=None, help="write the files here and keep them")
    ap.add_argument("--child", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        _child(args.child)
        return
    from wavetime.synthetic_ngsim import synthetic_ngsim, write_ngsim

    with tempfile.TemporaryDirectory() as tmp:
        out_dir = args.keep or Path(tmp)
        out_dir.mkdir(parents=True, exist_ok=True)
        for n in args.pairs:
            t0 = time.perf_counter()
            syn = synthetic_ngsim(
                n_per_lane=math.ceil(1.12 * n / 3) + 1, n_cutins=max(1, n // 22), seed=1
            )
            t1 = time.perf_counter()
            f = write_ngsim(syn, out_dir / f"ngsim_{n}.csv")
            t2 = time.perf_counter()
            proc = subprocess.run(
                [sys.executable, __file__, "--child", str(f)],
                check=True,
                capture_output=True,
                text=True,
            )
            r = json.loads(proc.stdout)
            size = f.stat().st_size / 2**20
            print(
                f"{n:>6} pairs wanted: {len(syn.rows):>9} rows, {size:7.1f} MiB file "
                f"(generate {t1 - t0:.1f} s, write {t2 - t1:.1f} s)\n"
                f"        read {r['read_s']:.2f} s + pair {r['pair_s']:.2f} s = "
                f"{r['read_s'] + r['pair_s']:.2f} s (+ every run's table "
                f"{r['runs_s']:.2f} s), peak RSS {r['peak_rss_mib']:.0f} MiB (after the "
                f"imports {r['peak_after_mib']['imports']:.0f}, reading "
                f"{r['peak_after_mib']['read']:.0f}, pairing "
                f"{r['peak_after_mib']['pair']:.0f}); "
                f"pieces {r['pieces']}, kept {r['kept']} (>= 30 s), dropped short "
                f"{r['dropped_short']}, canonical rows {r['canonical_rows']}"
            )


if __name__ == "__main__":
    main()

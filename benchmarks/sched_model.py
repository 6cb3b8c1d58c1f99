"""A list-scheduling model of the batch steps of ``bench_scaling.py --ngsim 10000
--batch-size 2500 --tau-models`` on 2 cores: the order in which ready jobs start, at random
(what equal Snakemake priorities give: the ILP scheduler then only fills the cores) or by
:data:`wavetime.workflow.steps.STEP_PRIORITY` (the longest chain of work ahead first).

Job durations: a 2.5 s start-up plus the exact job CPU per pair of that benchmark
(2026-12-22, idle, nproc 2; adf_vasicek after its groupby was removed) times the batch's
pairs (4 batches of 2500 and one of 89), all starting after the 60 s ingest. Printed: the
median, best and worst of 200 random orders and of the priority order (random only among
equal priorities), against the bound ingest + all job CPU / 2. A model, not a measurement:
what it leaves out (Snakemake's own work, I/O waits) is in bench_scaling.py's measured wall.

Run: ``PYTHONPATH=src python benchmarks/sched_model.py``
"""

from __future__ import annotations

import random
import statistics

from wavetime.workflow.steps import STEP_PRIORITY

#: job CPU per pair (ms)
MS = {
    "newell": 14.2,
    "wave_travel_time": 6.1,
    "adf_vasicek": 7.7,
    "ou_robust": 16.1,
    "tau_models": 30.9,
    "tau_models_steps": 14.6,
}
DEPS = {
    "newell": [],
    "wave_travel_time": ["newell"],
    "adf_vasicek": ["wave_travel_time"],
    "ou_robust": ["wave_travel_time"],
    "tau_models": ["wave_travel_time"],
    "tau_models_steps": ["tau_models"],
}
SIZES = [2500, 2500, 2500, 2500, 89]
START_S, INGEST_S, CORES = 2.5, 60.0, 2


def makespan(by_priority: bool, rng: random.Random) -> float:
    """End time of the last job of one simulated run."""
    length = {(s, k): START_S + MS[s] * n / 1000 for k, n in enumerate(SIZES) for s in MS}
    done: dict[tuple[str, int], float] = {}
    pending, running = set(length), []
    t, free = INGEST_S, CORES
    while pending or running:
        ready = [
            j
            for j in sorted(pending)
            if all(done.get((d, j[1]), float("inf")) <= t for d in DEPS[j[0]])
        ]
        rng.shuffle(ready)
        if by_priority:
            ready.sort(key=lambda j: -STEP_PRIORITY[j[0]])
        while free and ready:
            j = ready.pop(0)
            pending.discard(j)
            running.append((t + length[j], j))
            free -= 1
        running.sort()
        t, j = running.pop(0)
        done[j] = t
        free += 1
    return t


def main() -> None:
    rng = random.Random(1)
    for by_priority in (False, True):
        w = [makespan(by_priority, rng) for _ in range(200)]
        label = "STEP_PRIORITY" if by_priority else "random order "
        print(
            f"{label}  median {statistics.median(w):.0f} s, best {min(w):.0f}, worst {max(w):.0f}"
        )
    cpu = sum(START_S + MS[s] * n / 1000 for n in SIZES for s in MS)
    print(
        f"bound: ingest {INGEST_S:.0f} s + job CPU {cpu:.0f} s / {CORES} "
        f"= {INGEST_S + cpu / CORES:.0f} s"
    )


if __name__ == "__main__":
    main()

# Steps 1-5 per batch of runs: ingest, Newell GA (section 3.2, eq. 1-3, 6), tau~ and xi
# (eq. 4-5), ADF/Vasicek (eq. 7-16) and the robust OU fit. One job per (data set, batch of
# `batch_size` runs) instead of five per run, so Python start-up and imports are paid once
# per batch and a run's tables pass from step to step in memory (docs/DESIGN.md,
# "Batching"). Step 1 writes one canonical table per run ({dataset}/canonical/{run}.parquet,
# rules ingest_<dataset>_<k>); steps 2-5 write one batch table per step
# ({dataset}/batches/{step}/{k}.parquet, rules spine_<dataset>_<k>), which the gathers read:
# the DAG then holds one path per run, not seven (10^5 pairs: a dry run in seconds, not
# minutes). A track file (format ngsim | highd) is ingested by one job per file: it is read
# once, each of its leader-follower pieces written as a canonical run and each batch's
# pieces as one bundle (batches/canonical/{k}.parquet), the spine batch's single input.


def _rule_name(step, dataset, k):
    return f"{step}_{re.sub(r'[^A-Za-z0-9_]', '_', dataset)}_{k}"


def _paths(folder, dataset, runs):
    return [f"{R}/{dataset}/{folder}/{r}.parquet" for r in runs]


def _spine_params(dataset):
    """Steps 2-5's parameters, by step: what each batch table's config_hash is made of."""
    wave = to_params(wave_travel_time_step(S, dataset))
    newell = newell_step(S)
    return {
        "newell": {
            "newell": newell.calibration(),
            "identification": {
                "pool_w": newell.pool_w,
                "w_profile_points": newell.w_profile_points,
            },
        },
        "wave_travel_time": wave,
        "stationarity": to_params(adf_vasicek_step(S)),
        "ou_robust": {
            "dt_s": S.dt_s,
            "robust": to_params(S.ou_robust),
            "regression": S.adf.regression,
            "segments": wave["segments"],
            "segment_params": wave["segment_params"],
        },
    }


for _ds in DATASETS:
    # a file of many runs: a track file, or a run file whose pieces are kept (keep_pieces)
    _tracks = multi_run(config, _ds)
    if _tracks:
        for _i, (_file, _fruns) in enumerate(sorted(runs_by_file(_ds).items())):
            # every batch's canonical tables also in one bundle: the batch's single input
            # (batches of a track data set never span two files: common.smk)
            _bundles = {
                batch_table("canonical", _ds, _k): BATCHES[_ds][_k]
                for _k in sorted({BATCH_OF[_ds][r] for r in _fruns})
            }

            rule:
                name:
                    _rule_name("ingest_tracks", _ds, _i)
                input:
                    raw=_file,
                output:
                    canonical=_paths("canonical", _ds, _fruns),
                    bundles=list(_bundles),
                log:
                    f"{R}/logs/ingest/{_ds}/file_{_i}.log",
                benchmark:
                    f"{R}/benchmarks/ingest/{_ds}/file_{_i}.tsv"
                conda:
                    "../../envs/environment.yaml"
                resources:
                    mem_mb=1000,
                    runtime=30,
                params:
                    # small params: Snakemake stores them once per output file
                    # the file's (an OpenACC time window is the file's run's)
                    reader=reader_params(_ds, run_name(_file)),
                    batch_size=BATCH_SIZE,
                script:
                    "../scripts/ingest_tracks.py"

    for _k, _runs in enumerate(BATCHES[_ds]):
        if not _tracks:

            # step 1 apart, so that a change of steps 2-5 leaves the canonical tables (and
            # their consumers) alone
            rule:
                name:
                    _rule_name("ingest", _ds, _k)
                input:
                    raw=[RUNS[_ds][r] for r in _runs],
                output:
                    canonical=_paths("canonical", _ds, _runs),
                log:
                    f"{R}/logs/ingest/{_ds}/batch_{_k}.log",
                conda:
                    "../../envs/environment.yaml"
                resources:
                    mem_mb=1000,
                    runtime=5 + len(_runs),
                params:
                    reader=batch_reader_params(_ds, _runs),
                script:
                    "../scripts/ingest_batch.py"

        rule:
            name:
                _rule_name("spine", _ds, _k)
            input:
                **(
                    {"bundle": [batch_table("canonical", _ds, _k)]}
                    if _tracks
                    else {"canonical": _paths("canonical", _ds, _runs)}
                ),
            output:
                **{n: batch_table(step, _ds, _k) for n, step in BATCH_TABLES.items()},
            log:
                f"{R}/logs/spine/{_ds}/batch_{_k}.log",
            benchmark:
                f"{R}/benchmarks/spine/{_ds}/batch_{_k}.tsv"
            conda:
                "../../envs/environment.yaml"
            resources:
                mem_mb=1000,
                runtime=10 + len(_runs),
            params:
                dataset=_ds,
                runs=_runs,
                on_bad_input=S.read_settings(_ds).on_bad_input,
                # each step's own parameters: what its outputs' config_hash is made of
                **_spine_params(_ds),
            script:
                "../scripts/spine_batch.py"

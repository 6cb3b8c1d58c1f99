# Steps 1-5 per batch of runs: ingest, then one rule per step and batch: Newell GA (section
# 3.2, eq. 1-3, 6), tau~ and xi (eq. 4-5), ADF/Vasicek (eq. 7-16), the robust OU fit, the
# dt diagnostic and the adequacy tests (wavetime.workflow.steps.BATCH_STEPS). A job runs
# one step over `batch_size` runs, so Python start-up and imports are paid once per step and
# batch, and each rule's params are exactly that step's settings (a change reruns that step
# and what reads it, docs/RERUNS.md). Step 1 writes one canonical table per run
# ({dataset}/canonical/{run}.parquet, rules ingest_<dataset>_<k>); each later step one batch
# table ({dataset}/batches/{step}/{k}.parquet, rules {step}_<dataset>_<k>), which the next
# steps and the gathers read: the DAG holds one path per run, not seven (10^5 pairs: a dry
# run in seconds, not minutes). A track file (format ngsim | highd) is ingested by one job
# per file: it is read once, each of its leader-follower pieces written as a canonical run
# and each batch's pieces as one bundle (batches/canonical/{k}.parquet), the single
# canonical input of the batch's steps.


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
                    _rule_name("ingest_file", _ds, _i)
                input:
                    raw=_file,
                output:
                    # the bundles first: Snakemake's is_producer tries a rule's outputs in
                    # order and the steps ask for the bundles (DAG build at 10^5 pairs:
                    # 34 -> 24 s CPU, benchmarks/README.md)
                    bundles=list(_bundles),
                    canonical=_paths("canonical", _ds, _fruns),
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
                    "../scripts/ingest_file.py"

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

        for _step in BATCH_STEPS:

            rule:
                name:
                    _rule_name(_step, _ds, _k)
                input:
                    **_step_inputs(_step, _ds, _k, _tracks),
                output:
                    batch_table(_step, _ds, _k),
                log:
                    f"{R}/logs/{_step}/{_ds}/batch_{_k}.log",
                benchmark:
                    f"{R}/benchmarks/{_step}/{_ds}/batch_{_k}.tsv"
                # the longest chain of work ahead first (wavetime.workflow.steps.STEP_PRIORITY)
                priority: STEP_PRIORITY[_step]
                conda:
                    "../../envs/environment.yaml"
                resources:
                    mem_mb=1000,
                    runtime=5 + len(_runs),
                params:
                    step=_step,
                    dataset=_ds,
                    runs=_runs,
                    on_bad_input=S.read_settings(_ds).on_bad_input,
                    # exactly the step's settings: also its output's config_hash
                    settings=to_params(batch_step_settings(S, _step, _ds)),
                script:
                    "../scripts/batch_step.py"

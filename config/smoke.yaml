# CI smoke configuration: the real DAG on a small slice of the shipped data, small GA.
# Used as: snakemake -c2 --configfile config/smoke.yaml --replace-workflow-config
results_dir: results-smoke
seed: 7
dt_s: 0.1
reader:
  dt_tol_s: 0.001
  max_speed_mps: 70.0
  max_gap_s: 1.0
  min_duration_s: 30.0
  min_vehicles: 2
datasets:
  hefei:
    format: pairs
    path: data/raw/hefei
    pattern: "dataVehicle10[12].txt"
    segments: none
  vicolungo:
    format: openacc
    path: data/raw/openacc/Vicolungo
    pattern: "JRC-VC_280219_part3.csv.gz"
    position_method: path
    segments: oscillation
    time_windows_s:
      JRC-VC_280219_part3: [0.0, 178.0]
newell:
  tau_bounds_s: [0.1, 3.0]
  w_bounds_mps: [3.0, 8.0]
  vmax_mps: null
  n_starts: 2
  ga: {pop_size: 16, generations: 12, crossover_rate: 0.9, mutation_rate: 0.2,
       mutation_scale: 0.1, elite: 2, tournament: 3, polish_evals: 50}
  landscape: {tau_s: [0.1, 3.0, 12], w_mps: [1.0, 10.0, 10]}
segments: {min_drop_mps: 3.0, min_interval_s: 40.0, onset_fraction: 0.8}
adf: {regression: c, maxlag: 20, autolag: AIC, alpha_level: 0.05}
tables:
  table1: [hefei]
  table2: [vicolungo]
figures:
  fig03: {dataset: vicolungo, run: JRC-VC_280219_part3}
  fig08: {dataset: vicolungo, run: JRC-VC_280219_part3}
  pair_datasets: [hefei, vicolungo]
  window_s: 60.0

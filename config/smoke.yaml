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
  on_bad_input: stop      # stop | exclude (keep going: the run is left out and counted)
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
# The processing-robust OU fit of xi (docs/ALPHA.md): tau~ as the integral of an
# OU xi observed with measurement error, exact likelihood at step_s (wavetime.stats.integrated_ou),
# and the paper's eq. 14-16 at each interval of the dt diagnostic (figures/ou_by_interval.png)
ou_robust:
  step_s: 1.0
  min_obs: 30
  smoothing_s: auto       # known moving-average span of the positions (s), 0, or auto (detected)
  intervals_s: [0.1, 0.2, 0.5, 1.0, 2.0, 5.0]
  n_boot: 2000            # bootstrap of the table medians (series resampled)
  ljung_box_lags: 10      # Ljung-Box on the Vasicek residuals (model adequacy)

# Which stochastic process tau~ follows (issue 17, docs/TAU_MODELS.md)
tau_models:
  step_s: 1.0                # model step (s): tau~ subsampled every step_s
  steps_s: [0.5, 1.0, 2.0]   # step-invariance rows (s); [] for none
  smoothing_s: auto          # known moving-average span of the positions (s), 0, or auto
  min_obs: 30
  speed: true                # also each member with the follower's speed as a regressor
  n_boot: 200                # bootstrap of the which-process medians (series resampled)
  variogram_boot: 20         # parametric-bootstrap replicates of the model semivariograms

tables:
  table1: [hefei]
  table2: [vicolungo]
figures:
  fig03: {dataset: vicolungo, run: JRC-VC_280219_part3}
  fig08: {dataset: vicolungo, run: JRC-VC_280219_part3}
  pair_datasets: [hefei, vicolungo]
  window_s: 60.0
model:
  l_veh_m: 5.0
  paper_table3: {vmax_mps: 22.2222, a_mps2: 0.5, tau_s: 1.1, sigma_tilde_s: 0.055, s0_m: 2.0,
                 tau_tilde_max_s: 2.5}
sqrt_n: {n_followers: 8, leader_speed_mps: 11.1111, duration_s: 200.0, warmup_s: 50.0,
         n_runs: 20}
bottleneck:
  params: {vmax_mps: 22.2222, a_mps2: 1.0, tau_s: 1.1, sigma_tilde_s: 0.055, s0_m: 2.0,
           tau_tilde_max_s: 2.5}
  road_length_m: 640.0
  zone_start_frac: 0.8
  zone_length_m: 100.0
  density_veh_per_km: 30.0
  duration_s: 200.0
  output_dt_s: 1.0
  cases:
    c: {p_rub: 0.05, d_rub_mps2: 2.25, h_rub_s: 6.0}
    d: {p_rub: 0.5, d_rub_mps2: 0.6, h_rub_s: 2.0}
  ngsim: {path: null, lanes: [1, 5]}
ssa:
  fit_datasets: [hefei]
  leader: {dataset: hefei, run: dataVehicle101}
  smooth_s: 0.5
  bounds: {vmax_mps: 22.2222, a_max_mps2: 2.5, b_max_mps2: 3.0, s_jam_m: 2.0, time_gap_s: 0.5,
           time_gap_max_s: 3.0}
platoon_calibration:
  sets:
    vicolungo: {dataset: vicolungo}
  window_start_s: 20.0
  n_runs: 5
  bounds: &model_bounds
    vmax_mps: [10.0, 50.0]
    a_mps2: [0.1, 4.0]
    tau_s: [0.2, 3.0]
    sigma_tilde_s: [0.0, 0.15]
    s0_m: [0.1, 8.0]
    tau_tilde_max_s: [0.5, 5.0]
  ga: &model_ga {pop_size: 8, generations: 4, crossover_rate: 0.9, mutation_rate: 0.2,
                 mutation_scale: 0.1, elite: 2, tournament: 3, polish_evals: 10}
trajectory_calibration:
  datasets: [hefei]
  n_runs: 10
  bounds: *model_bounds
  ga: *model_ga
sensitivity:
  position_noise_m: [0.005, 0.01]   # white noise added to positions (GPS-like)
  w_scales: [0.8, 1.0, 1.2]
  adf_variants:
    BIC: {autolag: BIC}
prediction:
  datasets: [vicolungo]
  n_runs: 20
  models: [paper, paper_fitted, tau_model, laval, laval_published, newell]
  score_step_s: 1.0
  n_boot: 100
  block_s: 10.0
  laval_margin_m: 1.0
  laval_free_headway_s: 4.0
  laval_min_steps: 30

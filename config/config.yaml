# wavetime — full reproduction of Tian et al. on the shipped data.
# Point it at your own data with `snakemake -c2 --configfile my.yaml` (see README).
# Every key: config/README.md. Which keys rerun which jobs: docs/RERUNS.md.

results_dir: results
seed: 20190618            # every random draw derives from this (wavetime.meta.derive_seed)
dt_s: 0.1                 # declared sampling step of all trajectory data
# runs per job of each per-run analysis step (start-up and imports are paid once per job;
# outputs are the same bytes whatever the value; see docs/DESIGN.md, Batching)
batch_size: 250

# Readers and validation (wavetime.io.ReaderLimits)
reader:
  dt_tol_s: 0.001
  max_speed_mps: 70.0
  max_gap_s: 1.0          # GPS dropouts up to this are linearly filled; longer ones are an error
  min_duration_s: 30.0
  min_vehicles: 2
  on_bad_input: stop      # stop | exclude (keep going: the run is left out and counted)
  # position against speed, every format (defaults shown; wavetime.io.ReaderLimits):
  # max_step_error_m: 5.0 # a step whose position change misses the speeds' distance by more is a jump
  # max_backward_m: 0.1   # a larger backward move in one step is an error (keep it < w_low * dt_s)

# Data sets: format tidy | pairs | openacc; path = folder; pattern = glob of run files in it.
# segments: none | oscillation (cut each run into oscillation intervals, paper section 4)
# reader: {...} overrides reader.* for one data set, e.g. {max_gap_s: 6.0, on_bad_input: exclude};
#   also split_at_jumps: true (cut a run at a jump, keep its longest piece) and, for pairs,
#   time_column: auto | frame | seconds. A data set set to null (in --configfile) is removed.
datasets:
  hefei:
    format: pairs
    path: data/raw/hefei
    pattern: "dataVehicle*.txt"
    segments: none
  vicolungo:
    format: openacc
    path: data/raw/openacc/Vicolungo
    pattern: "JRC-VC_280219_part*.csv.gz"   # the two fully human-driven trips
    position_method: path
    segments: oscillation
    time_windows_s:
      # all five cars' GNSS positions jump by 6-77 m against their Doppler speed at 180-196 s
      JRC-VC_280219_part3: [0.0, 178.0]
  zalazone:               # 10-11-car ACC platoons (not human: not in Tables 1-2)
    format: openacc
    path: data/raw/openacc/ZalaZone
    pattern: "dynamic_part*.csv.gz"
    position_method: path
    latlon_unit: deg        # the ZalaZone files store degrees although the JRC notes say radians
    segments: none

# Newell calibration by GA (section 3.2, eq. 1-3, 6)
newell:
  tau_bounds_s: [0.1, 3.0]
  # eq. 6 identifies w only weakly (a long curved valley, docs/CHOICES.md): the bounds carry the
  # physics. 3-8 m/s = 11-29 km/h, the range of observed congested wave speeds; with
  # 1 m/s as lower bound half the Hefei pairs sit on it (delta = w tau below a car length).
  w_bounds_mps: [3.0, 8.0]
  vmax_mps: null          # null: 1.1 x the follower's maximum recorded speed
  n_starts: 3             # independent GA starts per pair (their spread is recorded)
  ga:                     # wavetime.ga.GAConfig (GA, then a bounded Nelder-Mead polish)
    pop_size: 16
    generations: 15
    crossover_rate: 0.9
    mutation_rate: 0.2
    mutation_scale: 0.1
    elite: 2
    tournament: 3
    polish_evals: 200
  pool_w: false           # true: one w per run (platoon), kinematic-wave theory (wavetime.wave_speed)
  w_profile_points: 41    # the eq. 6 profile in w behind w_low_mps/w_high_mps of newell.parquet
  landscape:              # RMSPE over a (tau, w) grid, for the identifiability figure
    tau_s: [0.1, 3.0, 59]
    w_mps: [1.0, 10.0, 46]

# Oscillation intervals (section 4) for datasets with segments: oscillation
segments:
  min_drop_mps: 3.0
  min_interval_s: 40.0
  onset_fraction: 0.8     # oscillation onset: speed still above v_min + 0.8 (v_peak - v_min)

# ADF tests on xi (statsmodels adfuller; arch's p-value function at its statistic)
adf:
  regression: c           # constant, no trend
  maxlag: 20
  autolag: AIC            # null: use maxlag exactly
  alpha_level: 0.05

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
  n_boot: 2000               # bootstrap of the which-process medians (series resampled)
  variogram_boot: 100        # parametric-bootstrap replicates of the model semivariograms
  pooled_boot: 99            # bootstrap replicates of the pooled iou-vs-ouf test (0: AICc)
  pooled_boot_max_work: 5000000  # its budget: replicates x samples of a group

# Tables 1-2: which datasets each table pools
tables:
  table1: [hefei]
  table2: [vicolungo]

# Figures 3-8: which data they show; pairs for Figs. 4-6 are picked by the paper's criteria
figures:
  fig03: {dataset: vicolungo, run: JRC-VC_280219_part2}
  fig08: {dataset: vicolungo, run: JRC-VC_280219_part2}
  pair_datasets: [hefei, vicolungo]   # candidate pairs for Figs. 4-7
  window_s: 60.0                      # Figs. 4-6 compare windows of this length

# ---------------------------------------------------------- stochastic model (sections 5-7)
# The stochastic Newell model (wavetime.model); vehicle length L_veh (sec. 6.1)
model:
  l_veh_m: 5.0
  paper_table3:           # the paper's Table 3 (vmax 80 km/h)
    vmax_mps: 22.2222
    a_mps2: 0.5
    tau_s: 1.1
    sigma_tilde_s: 0.055
    s0_m: 2.0
    tau_tilde_max_s: 2.5

# Fig. 9 - the sqrt(n) theorem: 25-car platoon (leader + 24) behind a 40 km/h leader
sqrt_n:
  n_followers: 24
  leader_speed_mps: 11.1111
  duration_s: 500.0
  warmup_s: 100.0
  n_runs: 100

# Fig. 11 - rubbernecking bottleneck (sec. 6.2); the density k is not printed in the paper
bottleneck:
  params: {vmax_mps: 22.2222, a_mps2: 1.0, tau_s: 1.1, sigma_tilde_s: 0.055, s0_m: 2.0,
           tau_tilde_max_s: 2.5}
  road_length_m: 640.0
  zone_start_frac: 0.8
  zone_length_m: 100.0
  density_veh_per_km: 30.0
  duration_s: 900.0
  output_dt_s: 0.5
  cases:                  # the two parameter sets of the Fig. 11 caption
    c: {p_rub: 0.05, d_rub_mps2: 2.25, h_rub_s: 6.0}
    d: {p_rub: 0.5, d_rub_mps2: 0.6, h_rub_s: 2.0}
  ngsim:                  # panels (a, b): NGSIM US-101 (not shippable); set path to a
    path: null            # standard NGSIM trajectory CSV to add them
    lanes: [1, 5]

# Fig. 14 - SSA-type comparison model (sec. 7; reconstructed, docs/CHOICES.md)
ssa:
  fit_datasets: [hefei]           # lambda, delay and OU residual fitted on these pairs
  leader: {dataset: hefei, run: dataVehicle101}
  smooth_s: 0.5
  bounds:
    vmax_mps: 22.2222
    a_max_mps2: 2.5
    b_max_mps2: 3.0
    s_jam_m: 2.0
    time_gap_s: 0.5
    time_gap_max_s: 3.0

# Table 3 + Fig. 10 - platoon oscillation calibration by GA (eq. 27). One parameter set per
# named set of runs; Fig. 10 shows the first set. Bounds per parameter (low == high fixes it).
platoon_calibration:
  sets:
    vicolungo: {dataset: vicolungo}       # 5 human-driven cars (paper: 25 cars, sec. 6.1)
    zalazone: {dataset: zalazone}         # 10-11 ACC cars: what an ACC platoon looks like
  window_start_s: 20.0    # targets from here on (skips the start-up transient)
  n_runs: 50              # stochastic replications per candidate (common random numbers)
  bounds: &model_bounds
    vmax_mps: [10.0, 50.0]
    a_mps2: [0.1, 4.0]
    tau_s: [0.2, 3.0]
    sigma_tilde_s: [0.0, 0.15]
    s0_m: [0.1, 8.0]
    tau_tilde_max_s: [0.5, 5.0]
  ga: &model_ga {pop_size: 24, generations: 25, crossover_rate: 0.9, mutation_rate: 0.2,
                 mutation_scale: 0.1, elite: 2, tournament: 3, polish_evals: 300}

# Figs. 12-13 - stochastic trajectory calibration (eq. 28-29), per leader-follower pair
trajectory_calibration:
  datasets: [hefei, vicolungo]
  n_runs: 200             # R of eq. 29
  bounds: *model_bounds
  ga: *model_ga

# Robustness of Tables 1-2 (docs/SCORECARD.md): w scaled (tau held: tau~ depends on w only)
# and other ADF lag rules
sensitivity:
  position_noise_m: [0.005, 0.01]   # white noise added to positions (GPS-like)
  w_scales: [0.8, 0.9, 1.0, 1.1, 1.2]
  adf_variants:
    BIC: {autolag: BIC}
    fixed_lag_5: {autolag: null, maxlag: 5}
    fixed_lag_40: {autolag: null, maxlag: 40}

# Issue 19 - does the stochastic model predict real platoons? (wavetime.prediction) Each
# platoon data set's followers simulated n_runs times behind the real leader, parameters from
# the other runs (leave-one-run-out), scored by CRPS and band coverage (config/README.md)
prediction:
  datasets: [vicolungo, zalazone]   # platoon data sets (runs of >= 3 vehicles)
  n_runs: 200
  models: [paper, paper_fitted, tau_model, laval, laval_published, newell]
  score_step_s: 0.5
  n_boot: 1000
  block_s: 10.0
  laval_margin_m: 1.0
  laval_free_headway_s: 4.0
  laval_min_steps: 30

$schema: "https://json-schema.org/draft/2020-12/schema"
description: wavetime configuration (config/config.yaml)
type: object
additionalProperties: false
$defs:
  posnum: {type: number, exclusiveMinimum: 0}
  bounds:
    type: array
    items: {type: number}
    minItems: 2
    maxItems: 2
  grid:
    description: "[start, stop, count] of a linspace"
    type: array
    items: {type: number}
    minItems: 3
    maxItems: 3
  ga:
    type: object
    additionalProperties: false
    properties:
      pop_size: {type: integer, minimum: 4}
      generations: {type: integer, minimum: 1}
      crossover_rate: {type: number, minimum: 0, maximum: 1}
      mutation_rate: {type: number, minimum: 0, maximum: 1}
      mutation_scale: {type: number, exclusiveMinimum: 0}
      elite: {type: integer, minimum: 0}
      tournament: {type: integer, minimum: 1}
      tol: {type: number, minimum: 0}
      patience: {type: integer, minimum: 1}
      polish_evals: {type: integer, minimum: 0}
  model_params:
    description: stochastic Newell parameters in Table 3 order (SI units)
    type: object
    additionalProperties: false
    required: [vmax_mps, a_mps2, tau_s, sigma_tilde_s, s0_m, tau_tilde_max_s]
    properties:
      vmax_mps: {$ref: "#/$defs/posnum"}
      a_mps2: {$ref: "#/$defs/posnum"}
      tau_s: {$ref: "#/$defs/posnum"}
      sigma_tilde_s: {type: number, minimum: 0}
      s0_m: {type: number, minimum: 0}
      tau_tilde_max_s: {$ref: "#/$defs/posnum"}
  model_bounds:
    type: object
    additionalProperties: false
    required: [vmax_mps, a_mps2, tau_s, sigma_tilde_s, s0_m, tau_tilde_max_s]
    properties:
      vmax_mps: {$ref: "#/$defs/bounds"}
      a_mps2: {$ref: "#/$defs/bounds"}
      tau_s: {$ref: "#/$defs/bounds"}
      sigma_tilde_s: {$ref: "#/$defs/bounds"}
      s0_m: {$ref: "#/$defs/bounds"}
      tau_tilde_max_s: {$ref: "#/$defs/bounds"}
  runset:
    type: object
    additionalProperties: false
    required: [dataset]
    properties:
      dataset: {type: string}
      runs: {type: array, items: {type: string}, minItems: 1}
  runref:
    type: object
    additionalProperties: false
    required: [dataset, run]
    properties:
      dataset: {type: string}
      run: {type: string}
  dataset:
    type: object
    additionalProperties: false
    required: [format, path, pattern]
    properties:
      format: {type: string, enum: [tidy, pairs, openacc, ngsim, highd]}
      path: {type: string}
      pattern: {type: string}
      position_method: {type: string, enum: [path, speed]}
      latlon_unit: {type: string, enum: [rad, deg]}
      max_jump_m: {$ref: "#/$defs/posnum"}
      max_position_gap_s: {$ref: "#/$defs/posnum"}
      vehicles: {type: array, items: {type: integer, minimum: 1}, minItems: 2}
      vehicles_by_run:
        description: "OpenACC: run -> the vehicles of that file to read (over vehicles:)"
        type: object
        additionalProperties: {type: array, items: {type: integer, minimum: 1}, minItems: 2}
      time_windows_s:
        description: "run -> [start, end] (s after the file's first row) to read"
        type: object
        additionalProperties: {$ref: "#/$defs/bounds"}
      segments: {type: string, enum: [none, oscillation], default: none}
      reader:
        description: "overrides of the top-level reader.* for this data set, plus split_at_jumps, keep_pieces, (pairs) time_column and (ngsim, highd) platoon_vehicles"
        type: object
        additionalProperties: false
        properties:
          dt_tol_s: {$ref: "#/$defs/posnum"}
          max_speed_mps: {$ref: "#/$defs/posnum"}
          max_gap_s: {type: number, minimum: 0}
          min_duration_s: {type: number, minimum: 0}
          min_vehicles: {type: integer, minimum: 2}
          max_step_error_m: {$ref: "#/$defs/posnum"}
          max_backward_m: {type: number, minimum: 0}
          negative_speed_tol_mps: {type: number, minimum: 0}
          stationary_speed_mps: {type: number, minimum: 0}
          on_bad_input: {type: string, enum: [stop, exclude]}
          split_at_gaps:
            description: "cut a run around a gap longer than max_gap_s (OpenACC: a GNSS dropout longer than max_position_gap_s; a vehicle missing keeps the pairs ahead) and keep every piece of at least min_duration_s as its own run {run}_t{first step}"
            type: boolean
          split_at_jumps:
            description: "cut a run at a position jump (or backward move) and keep its longest piece, instead of stopping"
            type: boolean
          keep_pieces:
            description: "pieces of a run cut at jumps or leader changes: the longest (default), or all of at least min_duration_s, each its own run {run}_t{first step}"
            type: string
            enum: [longest, all]
          time_column:
            description: "pairs format: column 1 is a frame index or a time in s (auto: from its step)"
            type: string
            enum: [auto, frame, seconds]
          platoon_vehicles:
            description: "ngsim / highd only: cut each track file into platoon pieces of this many chained vehicles (1..K, wavetime.io.platoons_from_tracks) instead of leader-follower pairs (absent: pairs)"
            type: integer
            minimum: 3
properties:
  results_dir: {type: string}
  seed: {type: integer, minimum: 0}
  batch_size:
    description: "runs per job of each per-run step (ingest and steps 2-5: Newell, wave travel time, ADF/Vasicek, the robust fit, the dt diagnostic, the adequacy tests); outputs do not depend on it"
    type: integer
    minimum: 1
    default: 250
  dt_s: {$ref: "#/$defs/posnum"}
  reader:
    type: object
    additionalProperties: false
    properties:
      dt_tol_s: {$ref: "#/$defs/posnum", default: 0.001}
      max_speed_mps: {$ref: "#/$defs/posnum", default: 70.0}
      max_gap_s: {type: number, minimum: 0, default: 1.0}
      min_duration_s: {type: number, minimum: 0, default: 30.0}
      min_vehicles: {type: integer, minimum: 2, default: 2}
      max_step_error_m: {$ref: "#/$defs/posnum", default: 5.0}
      max_backward_m: {type: number, minimum: 0, default: 0.1}
      negative_speed_tol_mps:
        description: "speeds in [-this, 0) (GNSS noise at standstill) are set to 0 and counted; below it the run is refused"
        type: number
        minimum: 0
        default: 0.5
      stationary_speed_mps:
        description: "a pair whose leader's mean speed is below this (a queue at a signal) is left out at ingest and counted; 0 keeps it"
        type: number
        minimum: 0
        default: 1.0
      on_bad_input: {type: string, enum: [stop, exclude], default: stop}
  datasets:
    type: object
    minProperties: 1
    propertyNames: {pattern: "^[A-Za-z0-9_-]+$"}
    additionalProperties: {$ref: "#/$defs/dataset"}
  newell:
    type: object
    additionalProperties: false
    required: [tau_bounds_s, w_bounds_mps, n_starts, ga, landscape]
    properties:
      tau_bounds_s: {$ref: "#/$defs/bounds"}
      w_bounds_mps: {$ref: "#/$defs/bounds"}
      vmax_mps: {type: [number, "null"], default: null}
      n_starts: {type: integer, minimum: 1}
      ga: {$ref: "#/$defs/ga"}
      landscape:
        type: object
        additionalProperties: false
        properties:
          tau_s: {$ref: "#/$defs/grid", default: [0.1, 3.0, 59]}
          w_mps: {$ref: "#/$defs/grid", default: [1.0, 10.0, 46]}
      pool_w:
        description: "one wave speed per run (platoon): the w maximising the pairs' summed eq. 6 profile likelihood"
        type: boolean
        default: false
      w_profile_points: {type: integer, minimum: 3, default: 41}
  segments:
    type: object
    additionalProperties: false
    properties:
      min_drop_mps: {$ref: "#/$defs/posnum", default: 3.0}
      min_interval_s: {$ref: "#/$defs/posnum", default: 40.0}
      onset_fraction: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1, default: 0.8}
  adf:
    type: object
    additionalProperties: false
    properties:
      regression: {type: string, enum: [n, c, ct, ctt], default: c}
      maxlag: {type: [integer, "null"], minimum: 0, default: 20}
      autolag: {type: [string, "null"], enum: [AIC, BIC, t-stat, null], default: AIC}
      alpha_level: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1, default: 0.05}
  ou_robust:
    description: "the processing-robust OU fit of xi (integrated OU + measurement error) and the dt diagnostic"
    type: object
    additionalProperties: false
    properties:
      step_s: {$ref: "#/$defs/posnum", default: 1.0}
      min_obs: {type: integer, minimum: 10, default: 30}
      smoothing_s:
        description: "span of a known centred moving average of the positions (s), 0 for none, or auto"
        oneOf: [{const: auto}, {type: number, minimum: 0}]
        default: auto
      intervals_s:
        type: array
        items: {$ref: "#/$defs/posnum"}
        minItems: 1
        default: [0.1, 0.2, 0.5, 1.0, 2.0, 5.0]
      n_boot: {type: integer, minimum: 100, default: 2000}
      ljung_box_lags: {type: integer, minimum: 1, default: 10}
  tau_models:
    description: "which stochastic process tau~ follows (issue 17, docs/TAU_MODELS.md): iou (the paper's), ou, ouf, each also with the follower's speed"
    type: object
    additionalProperties: false
    properties:
      step_s: {$ref: "#/$defs/posnum", default: 1.0, description: "model step (s): tau~ subsampled every step_s"}
      steps_s:
        description: "steps (s) of the step-invariance rows (plain members refitted, the adopted smoothing held); [] for none"
        type: array
        items: {$ref: "#/$defs/posnum"}
        default: [0.5, 1.0, 2.0]
      smoothing_s:
        description: "span of a known centred moving average of the positions (s), 0 for none, or auto"
        oneOf: [{const: auto}, {type: number, minimum: 0}]
        default: auto
      min_obs: {type: integer, minimum: 10, default: 30, description: "fewest samples at step_s for a fit"}
      speed: {type: boolean, default: true, description: "also fit each member with the follower's speed as a regressor"}
      n_boot: {type: integer, minimum: 100, default: 2000, description: "bootstrap resamples of the which-process medians"}
      variogram_boot: {type: integer, minimum: 10, default: 100, description: "parametric-bootstrap replicates of the model semivariograms"}
      pooled_boot: {type: integer, minimum: 0, default: 99, description: "parametric-bootstrap replicates of the pooled iou-vs-ouf likelihood ratio (0: plain AICc)"}
      pooled_boot_max_work: {type: integer, minimum: 0, default: 5000000, description: "budget of that bootstrap, replicates x samples of a group; fewer replicates above it, below 20 the test on a seeded subsample of the series"}
  tables:
    type: object
    additionalProperties: false
    properties:
      table1: {type: array, items: {type: string}, default: []}
      table2: {type: array, items: {type: string}, default: []}
  figures:
    type: object
    additionalProperties: false
    properties:
      fig03: {$ref: "#/$defs/runref"}
      fig08: {$ref: "#/$defs/runref"}
      pair_datasets: {type: array, items: {type: string}, minItems: 1}
      window_s: {$ref: "#/$defs/posnum", default: 60.0}
  model:
    type: object
    additionalProperties: false
    required: [l_veh_m, paper_table3]
    properties:
      l_veh_m: {$ref: "#/$defs/posnum"}
      paper_table3: {$ref: "#/$defs/model_params"}
  sqrt_n:
    type: object
    additionalProperties: false
    required: [n_followers, leader_speed_mps, duration_s, warmup_s, n_runs]
    properties:
      n_followers: {type: integer, minimum: 1}
      leader_speed_mps: {$ref: "#/$defs/posnum"}
      duration_s: {$ref: "#/$defs/posnum"}
      warmup_s: {type: number, minimum: 0}
      n_runs: {type: integer, minimum: 2}
  bottleneck:
    type: object
    additionalProperties: false
    required: [params, road_length_m, zone_start_frac, zone_length_m, density_veh_per_km,
               duration_s, output_dt_s, cases]
    properties:
      params: {$ref: "#/$defs/model_params"}
      road_length_m: {$ref: "#/$defs/posnum"}
      zone_start_frac: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1}
      zone_length_m: {$ref: "#/$defs/posnum"}
      density_veh_per_km: {$ref: "#/$defs/posnum"}
      duration_s: {$ref: "#/$defs/posnum"}
      output_dt_s: {$ref: "#/$defs/posnum"}
      cases:
        type: object
        minProperties: 1
        propertyNames: {pattern: "^[A-Za-z0-9_]+$"}
        additionalProperties:
          type: object
          additionalProperties: false
          required: [p_rub, d_rub_mps2, h_rub_s]
          properties:
            p_rub: {type: number, minimum: 0, maximum: 1}
            d_rub_mps2: {type: number, minimum: 0}
            h_rub_s: {type: number, minimum: 0}
      ngsim:
        type: object
        additionalProperties: false
        properties:
          path: {type: [string, "null"], default: null}
          lanes: {type: array, items: {type: integer}, default: [1, 5]}
  ssa:
    type: object
    additionalProperties: false
    required: [fit_datasets, leader, smooth_s, bounds]
    properties:
      fit_datasets: {type: array, items: {type: string}, minItems: 1}
      leader: {$ref: "#/$defs/runref"}
      smooth_s: {type: number, minimum: 0}
      bounds:
        type: object
        additionalProperties: false
        required: [vmax_mps, a_max_mps2, b_max_mps2, s_jam_m, time_gap_s]
        properties:
          vmax_mps: {$ref: "#/$defs/posnum"}
          a_max_mps2: {$ref: "#/$defs/posnum"}
          b_max_mps2: {$ref: "#/$defs/posnum"}
          s_jam_m: {$ref: "#/$defs/posnum"}
          time_gap_s: {type: number, minimum: 0}
          time_gap_max_s: {$ref: "#/$defs/posnum"}
  platoon_calibration:
    type: object
    additionalProperties: false
    required: [sets, window_start_s, n_runs, bounds, ga]
    properties:
      sets:
        type: object
        minProperties: 1
        propertyNames: {pattern: "^[A-Za-z0-9_]+$"}
        additionalProperties: {$ref: "#/$defs/runset"}
      window_start_s: {type: number, minimum: 0}
      n_runs: {type: integer, minimum: 1}
      bounds: {$ref: "#/$defs/model_bounds"}
      ga: {$ref: "#/$defs/ga"}
  trajectory_calibration:
    type: object
    additionalProperties: false
    required: [datasets, n_runs, bounds, ga]
    properties:
      datasets: {type: array, items: {type: string}, minItems: 1}
      n_runs: {type: integer, minimum: 1}
      bounds: {$ref: "#/$defs/model_bounds"}
      ga: {$ref: "#/$defs/ga"}
  sensitivity:
    type: object
    additionalProperties: false
    required: [w_scales, adf_variants]
    properties:
      w_scales: {type: array, items: {$ref: "#/$defs/posnum"}, minItems: 1}
      position_noise_m: {type: array, items: {$ref: "#/$defs/posnum"}, default: []}
      adf_variants:
        type: object
        additionalProperties:
          type: object
          additionalProperties: false
          properties:
            regression: {type: string, enum: [n, c, ct, ctt]}
            maxlag: {type: [integer, "null"], minimum: 0}
            autolag: {type: [string, "null"], enum: [AIC, BIC, t-stat, null]}
  prediction:
    description: "issue 19: prediction of real platoons driven by the real leader, leave-one-run-out"
    type: object
    additionalProperties: false
    properties:
      datasets: {type: array, items: {type: string}, default: []}
      n_runs: {type: integer, minimum: 1, default: 200}
      models:
        type: array
        minItems: 1
        items: {type: string, enum: [paper, paper_fitted, tau_model, laval, laval_published, newell]}
        default: [paper, paper_fitted, tau_model, laval, laval_published, newell]
      score_step_s: {type: number, minimum: 0, default: 0.5}
      n_boot: {type: integer, minimum: 1, default: 1000}
      block_s: {type: number, exclusiveMinimum: 0, default: 10.0}
      laval_margin_m: {type: number, exclusiveMinimum: 0, default: 1.0}
      laval_free_headway_s: {type: number, exclusiveMinimum: 0, default: 4.0}
      laval_min_steps: {type: integer, minimum: 1, default: 30}
required: [results_dir, seed, dt_s, datasets, newell, adf, tables, figures, model, sqrt_n,
           bottleneck, ssa, platoon_calibration, trajectory_calibration, sensitivity]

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
      format: {type: string, enum: [tidy, pairs, openacc]}
      path: {type: string}
      pattern: {type: string}
      position_method: {type: string, enum: [path, speed]}
      latlon_unit: {type: string, enum: [rad, deg]}
      max_jump_m: {$ref: "#/$defs/posnum"}
      max_position_gap_s: {$ref: "#/$defs/posnum"}
      vehicles: {type: array, items: {type: integer, minimum: 1}, minItems: 2}
      time_windows_s:
        description: "run -> [start, end] (s after the file's first row) to read"
        type: object
        additionalProperties: {$ref: "#/$defs/bounds"}
      segments: {type: string, enum: [none, oscillation]}
properties:
  results_dir: {type: string}
  seed: {type: integer, minimum: 0}
  dt_s: {$ref: "#/$defs/posnum"}
  reader:
    type: object
    additionalProperties: false
    properties:
      dt_tol_s: {$ref: "#/$defs/posnum"}
      max_speed_mps: {$ref: "#/$defs/posnum"}
      max_gap_s: {type: number, minimum: 0}
      min_duration_s: {type: number, minimum: 0}
      min_vehicles: {type: integer, minimum: 2}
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
      vmax_mps: {type: [number, "null"]}
      n_starts: {type: integer, minimum: 1}
      ga: {$ref: "#/$defs/ga"}
      landscape:
        type: object
        additionalProperties: false
        properties:
          tau_s: {$ref: "#/$defs/grid"}
          w_mps: {$ref: "#/$defs/grid"}
  segments:
    type: object
    additionalProperties: false
    properties:
      min_drop_mps: {$ref: "#/$defs/posnum"}
      min_interval_s: {$ref: "#/$defs/posnum"}
      onset_fraction: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1}
  adf:
    type: object
    additionalProperties: false
    properties:
      regression: {type: string, enum: [n, c, ct, ctt]}
      maxlag: {type: [integer, "null"], minimum: 0}
      autolag: {type: [string, "null"], enum: [AIC, BIC, t-stat, null]}
      alpha_level: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1}
  tables:
    type: object
    additionalProperties: false
    properties:
      table1: {type: array, items: {type: string}}
      table2: {type: array, items: {type: string}}
  figures:
    type: object
    additionalProperties: false
    properties:
      fig03: {$ref: "#/$defs/runref"}
      fig08: {$ref: "#/$defs/runref"}
      pair_datasets: {type: array, items: {type: string}, minItems: 1}
      window_s: {$ref: "#/$defs/posnum"}
required: [results_dir, seed, dt_s, datasets, newell, adf, tables, figures]

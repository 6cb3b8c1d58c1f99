"""The settings of every config section and step as frozen dataclasses, built once.

:meth:`Settings.from_config` turns the validated config (``config/config.yaml`` and any
``--configfile``, checked against ``config/schema/config.schema.yaml``) into one
:class:`Settings`; every rule's ``params`` come from it, so each default is written here and
nowhere else (a key absent from the config takes the field's default; ``None`` in a field
marked :data:`OMIT_UNSET` means "the library's own default": :class:`wavetime.ga.GAConfig`
for a GA, :class:`wavetime.io.ReaderLimits` for a reader limit). ``tests/test_settings.py``
checks that ``config/config.yaml``, the schema's ``default:`` entries and these fields agree.

Snakemake compares a rule's ``params`` by their ``repr`` and ignores what it cannot represent
(a dataclass), so a rule passes :func:`to_params` of its settings (plain dicts, keys sorted:
the order of keys in a user's config cannot trigger a rerun) and its script rebuilds
the dataclass with :func:`from_params`. The same dict is the output's ``config_hash``
(:func:`wavetime.meta.write_parquet`). This module imports nothing of the science (the
Snakefile imports it: no numba, statsmodels, scipy or matplotlib at DAG-build time).
"""

from __future__ import annotations

import dataclasses
import types
import typing
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, TypeVar, cast

__all__ = [
    "OMIT_UNSET",
    "READER_LIMIT_DEFAULTS",
    "Adf",
    "Bottleneck",
    "BottleneckCase",
    "Dataset",
    "DatasetReader",
    "Figures",
    "GA",
    "Landscape",
    "Model",
    "ModelBounds",
    "ModelParams",
    "Newell",
    "NgsimPanels",
    "OuRobust",
    "TauModels",
    "PlatoonCalibration",
    "Prediction",
    "PredictionOptions",
    "ReadSettings",
    "Reader",
    "RunRef",
    "RunSet",
    "Segments",
    "Sensitivity",
    "Settings",
    "SqrtN",
    "Ssa",
    "SsaBounds",
    "Tables",
    "TrajectoryCalibration",
    "from_params",
    "to_params",
]

#: field metadata: a ``None`` value is left out of :func:`to_params` (the library's default)
OMIT_UNSET = {"omit_unset": True}

T = TypeVar("T")


def _unset() -> Any:
    return field(default=None, metadata=OMIT_UNSET)


# ----------------------------------------------------------------------- conversions
def to_params(obj: Any) -> Any:
    """Plain data of a settings object: dataclasses and mappings as dicts with their keys
    sorted, tuples as lists.

    Fields marked :data:`OMIT_UNSET` whose value is ``None`` are left out, so the dict holds
    the keys the config set (a library default is not written twice). Keys are sorted so
    that a rule's ``params`` (compared by ``repr``) and what a step builds from a mapping's
    order (e.g. the column order of Table 3) never depend on the order of keys in a config
    file or of fields in a class.
    """
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        out = {}
        for f in sorted(dataclasses.fields(obj), key=lambda f: f.name):
            value = getattr(obj, f.name)
            if value is None and f.metadata.get("omit_unset"):
                continue
            out[f.name] = to_params(value)
        return out
    if isinstance(obj, Mapping):
        return {k: to_params(obj[k]) for k in sorted(obj)}
    if isinstance(obj, (list, tuple)):
        return [to_params(v) for v in obj]
    return obj


def _convert(hint: Any, value: Any) -> Any:
    if value is None:
        return None
    origin = typing.get_origin(hint)
    args = typing.get_args(hint)
    if origin in (typing.Union, types.UnionType):
        inner = [a for a in args if a is not type(None)]
        return _convert(inner[0], value) if len(inner) == 1 else value
    if dataclasses.is_dataclass(hint) and isinstance(hint, type):
        return from_params(hint, value)
    if origin is tuple:
        if len(args) == 2 and args[1] is Ellipsis:
            return tuple(_convert(args[0], v) for v in value)
        return tuple(_convert(a, v) for a, v in zip(args, value, strict=True))
    if origin in (dict, Mapping) or hint in (dict, Mapping):
        # named entries in key order: the order of keys in a config file changes nothing
        vt = args[1] if len(args) == 2 else Any
        return {k: _convert(vt, value[k]) for k in sorted(value)}
    if isinstance(value, Mapping):
        return {k: _convert(Any, value[k]) for k in sorted(value)}
    return value


def from_params(cls: type[T], data: Mapping[str, Any] | None) -> T:
    """Build a settings dataclass from its config section or its :func:`to_params`.

    Keys missing from ``data`` take the field's default; nested sections are built
    recursively, lists become tuples.
    """
    hints = typing.get_type_hints(cls)
    given = dict(data or {})
    kwargs = {
        f.name: _convert(hints[f.name], given[f.name])
        for f in dataclasses.fields(cast(Any, cls))
        if f.name in given
    }
    return cls(**kwargs)


# ----------------------------------------------------------------------- readers
#: the readers' limits and their defaults: :class:`wavetime.io.ReaderLimits` takes its
#: defaults from here (a ``reader.*`` key the config leaves out is the reader's default)
READER_LIMIT_DEFAULTS: dict[str, float] = {
    "dt_s": 0.1,
    "dt_tol_s": 1e-3,
    "max_speed_mps": 70.0,
    "max_gap_s": 1.0,
    "min_duration_s": 30.0,
    "min_vehicles": 2,
    "spacing_tol_m": 0.0,
    "max_step_error_m": 5.0,
    "max_backward_m": 0.1,
    "negative_speed_tol_mps": 0.5,
    "stationary_speed_mps": 1.0,
}


@dataclass(frozen=True)
class Reader:
    """``reader``: the readers' limits (:class:`wavetime.io.ReaderLimits` fields; ``None``
    is the reader's own default) and what to do with a run they refuse."""

    dt_tol_s: float | None = _unset()
    max_speed_mps: float | None = _unset()
    max_gap_s: float | None = _unset()
    min_duration_s: float | None = _unset()
    min_vehicles: int | None = _unset()
    max_step_error_m: float | None = _unset()
    max_backward_m: float | None = _unset()
    negative_speed_tol_mps: float | None = _unset()
    stationary_speed_mps: float | None = _unset()
    on_bad_input: str = "stop"


#: data set ``reader:`` keys that are reader options, not :class:`wavetime.io.ReaderLimits`
READER_OPTION_KEYS = (
    "split_at_jumps",
    "time_column",
    "keep_pieces",
    "split_at_gaps",
    "platoon_vehicles",
)

#: OpenACC keys of a data set entry that are reader options
OPENACC_OPTIONS = ("position_method", "latlon_unit", "max_jump_m", "max_position_gap_s", "vehicles")


@dataclass(frozen=True)
class DatasetReader:
    """``datasets.X.reader``: overrides of ``reader.*`` for one data set, and the reader
    options (``None``: the reader's default)."""

    dt_tol_s: float | None = _unset()
    max_speed_mps: float | None = _unset()
    max_gap_s: float | None = _unset()
    min_duration_s: float | None = _unset()
    min_vehicles: int | None = _unset()
    max_step_error_m: float | None = _unset()
    max_backward_m: float | None = _unset()
    negative_speed_tol_mps: float | None = _unset()
    stationary_speed_mps: float | None = _unset()
    on_bad_input: str | None = _unset()
    split_at_jumps: bool | None = _unset()
    keep_pieces: str | None = _unset()
    time_column: str | None = _unset()
    split_at_gaps: bool | None = _unset()
    #: track formats (ngsim, highd): ``K >= 3`` cuts each file into K-vehicle platoon pieces
    #: (:func:`wavetime.io.platoons_from_tracks`); ``None``: its leader-follower pairs
    platoon_vehicles: int | None = _unset()


@dataclass(frozen=True)
class ReadSettings:
    """Everything the reader of one run file needs (the ingest's ``params`` and its
    outputs' ``config_hash``): the format, the limits set (with ``dt_s``), the reader
    options set and ``on_bad_input``."""

    format: str
    limits: dict[str, Any]
    options: dict[str, Any]
    on_bad_input: str = "stop"


@dataclass(frozen=True)
class Dataset:
    """One entry of ``datasets``."""

    format: str
    path: str
    pattern: str
    segments: str = "none"
    position_method: str | None = _unset()
    latlon_unit: str | None = _unset()
    max_jump_m: float | None = _unset()
    max_position_gap_s: float | None = _unset()
    vehicles: tuple[int, ...] | None = _unset()
    time_windows_s: dict[str, tuple[float, float]] = field(default_factory=dict)
    vehicles_by_run: dict[str, tuple[int, ...]] = field(default_factory=dict)
    reader: DatasetReader = field(default_factory=DatasetReader)


# ----------------------------------------------------------------------- steps 2-5
@dataclass(frozen=True)
class GA:
    """A GA section (:class:`wavetime.ga.GAConfig` fields; ``None``: its default)."""

    pop_size: int | None = _unset()
    generations: int | None = _unset()
    crossover_rate: float | None = _unset()
    mutation_rate: float | None = _unset()
    mutation_scale: float | None = _unset()
    elite: int | None = _unset()
    tournament: int | None = _unset()
    tol: float | None = _unset()
    patience: int | None = _unset()
    polish_evals: int | None = _unset()


@dataclass(frozen=True)
class Landscape:
    """``newell.landscape``: the eq. 6 RMSPE grid, ``[start, stop, count]`` each."""

    tau_s: tuple[float, float, int] = (0.1, 3.0, 59)
    w_mps: tuple[float, float, int] = (1.0, 10.0, 46)


@dataclass(frozen=True)
class Newell:
    """``newell``: Newell's calibration by GA (section 3.2, eq. 1-3, 6)."""

    tau_bounds_s: tuple[float, float]
    w_bounds_mps: tuple[float, float]
    n_starts: int
    ga: GA
    landscape: Landscape = field(default_factory=Landscape)
    vmax_mps: float | None = None
    pool_w: bool = False
    w_profile_points: int = 41


@dataclass(frozen=True)
class Segments:
    """``segments``: the oscillation intervals (section 4) of ``segments: oscillation``
    data sets (:func:`wavetime.wave.oscillation_intervals`)."""

    min_drop_mps: float = 3.0
    min_interval_s: float = 40.0
    onset_fraction: float = 0.8


@dataclass(frozen=True)
class Adf:
    """``adf``: the ADF tests of ξ (eq. 7-10)."""

    regression: str = "c"
    maxlag: int | None = 20
    autolag: str | None = "AIC"
    alpha_level: float = 0.05


@dataclass(frozen=True)
class OuRobust:
    """``ou_robust``: the processing-robust OU fit, the Δt diagnostic, the adequacy tests
    and the bootstrap of the table medians."""

    step_s: float = 1.0
    min_obs: int = 30
    smoothing_s: float | str = "auto"
    intervals_s: tuple[float, ...] = (0.1, 0.2, 0.5, 1.0, 2.0, 5.0)
    n_boot: int = 2000
    ljung_box_lags: int = 10


@dataclass(frozen=True)
class TauModels:
    """``tau_models``: which stochastic process τ̃ follows (issue 17): the model comparison
    of every series, its step invariance and the data-set tables."""

    step_s: float = 1.0
    steps_s: tuple[float, ...] = (0.5, 1.0, 2.0)
    smoothing_s: float | str = "auto"
    min_obs: int = 30
    speed: bool = True
    n_boot: int = 2000
    variogram_boot: int = 100
    pooled_boot: int = 99
    pooled_boot_max_work: int = 5_000_000


# ----------------------------------------------------------------------- tables, figures
@dataclass(frozen=True)
class Tables:
    """``tables``: the data sets each of Tables 1-2 pools."""

    table1: tuple[str, ...] = ()
    table2: tuple[str, ...] = ()


@dataclass(frozen=True)
class RunRef:
    """One run of one data set."""

    dataset: str
    run: str


@dataclass(frozen=True)
class Figures:
    """``figures``: the data Figs. 3-8 show."""

    fig03: RunRef
    fig08: RunRef
    pair_datasets: tuple[str, ...]
    window_s: float = 60.0


# ----------------------------------------------------------------------- the stochastic model
@dataclass(frozen=True)
class ModelParams:
    """The stochastic Newell model's parameters in Table 3 order (SI units);
    :class:`wavetime.model.StochasticNewellParams` adds the vehicle length and checks them."""

    vmax_mps: float
    a_mps2: float
    tau_s: float
    sigma_tilde_s: float
    s0_m: float
    tau_tilde_max_s: float


@dataclass(frozen=True)
class Model:
    """``model``: the vehicle length and the paper's Table 3."""

    l_veh_m: float
    paper_table3: ModelParams


@dataclass(frozen=True)
class SqrtN:
    """``sqrt_n``: the √n theorem experiment (Fig. 9)."""

    n_followers: int
    leader_speed_mps: float
    duration_s: float
    warmup_s: float
    n_runs: int


@dataclass(frozen=True)
class BottleneckCase:
    """One rubbernecking case of Fig. 11."""

    p_rub: float
    d_rub_mps2: float
    h_rub_s: float


@dataclass(frozen=True)
class NgsimPanels:
    """``bottleneck.ngsim``: Fig. 11 (a, b) from an NGSIM file, if given."""

    path: str | None = None
    lanes: tuple[int, ...] = (1, 5)


@dataclass(frozen=True)
class Bottleneck:
    """``bottleneck``: the rubbernecking bottleneck (Fig. 11, section 6.2)."""

    params: ModelParams
    road_length_m: float
    zone_start_frac: float
    zone_length_m: float
    density_veh_per_km: float
    duration_s: float
    output_dt_s: float
    cases: dict[str, BottleneckCase]
    ngsim: NgsimPanels = field(default_factory=NgsimPanels)


@dataclass(frozen=True)
class SsaBounds:
    """``ssa.bounds``."""

    vmax_mps: float
    a_max_mps2: float
    b_max_mps2: float
    s_jam_m: float
    time_gap_s: float
    time_gap_max_s: float | None = _unset()


@dataclass(frozen=True)
class Ssa:
    """``ssa``: the SSA-type comparison model (Fig. 14, section 7)."""

    fit_datasets: tuple[str, ...]
    leader: RunRef
    smooth_s: float
    bounds: SsaBounds


@dataclass(frozen=True)
class ModelBounds:
    """GA bounds of the stochastic model's parameters, ``[low, high]`` each."""

    vmax_mps: tuple[float, float]
    a_mps2: tuple[float, float]
    tau_s: tuple[float, float]
    sigma_tilde_s: tuple[float, float]
    s0_m: tuple[float, float]
    tau_tilde_max_s: tuple[float, float]


@dataclass(frozen=True)
class RunSet:
    """A named set of runs (all the data set's if ``runs`` is empty)."""

    dataset: str
    runs: tuple[str, ...] | None = _unset()


@dataclass(frozen=True)
class _Calibration:
    """A GA calibration of the stochastic model: replications per candidate, bounds, GA."""

    n_runs: int
    bounds: ModelBounds
    ga: GA


@dataclass(frozen=True)
class PlatoonCalibration(_Calibration):
    """``platoon_calibration``: Table 3 and Fig. 10 (eq. 27)."""

    sets: dict[str, RunSet]
    window_start_s: float


@dataclass(frozen=True)
class TrajectoryCalibration(_Calibration):
    """``trajectory_calibration``: Figs. 12-13 (eq. 28-29)."""

    datasets: tuple[str, ...]


@dataclass(frozen=True)
class Sensitivity:
    """``sensitivity``: Tables 1-2 under a scaled w, other ADF lag rules, position noise."""

    w_scales: tuple[float, ...]
    adf_variants: dict[str, dict[str, Any]]
    position_noise_m: tuple[float, ...] = ()


#: the models of the prediction step (issue 19), in table order (``tau_model``: the selected
#: member of issue 17; ``laval_published``: Laval et al.'s own beta, sigma~ beside the ones
#: estimated here); ``wavetime.prediction.MODEL_NAMES``
PREDICTION_MODELS = ("paper", "paper_fitted", "tau_model", "laval", "laval_published", "newell")


@dataclass(frozen=True)
class PredictionOptions:
    """The ``prediction`` keys one data set's prediction depends on (all but ``datasets``;
    :class:`wavetime.prediction.PredictionSettings` holds the meaning of each)."""

    n_runs: int = 200
    models: tuple[str, ...] = PREDICTION_MODELS
    score_step_s: float = 0.5
    n_boot: int = 1000
    block_s: float = 10.0
    laval_margin_m: float = 1.0
    laval_free_headway_s: float = 4.0
    laval_min_steps: int = 30


@dataclass(frozen=True)
class Prediction(PredictionOptions):
    """``prediction``: issue 19, real platoons predicted from the real leader: the data sets
    and their :class:`PredictionOptions`."""

    datasets: tuple[str, ...] = ()


# ----------------------------------------------------------------------- the whole config
@dataclass(frozen=True)
class Settings:
    """The whole validated config, one dataclass per section."""

    results_dir: str
    seed: int
    dt_s: float
    datasets: dict[str, Dataset]
    newell: Newell
    tables: Tables
    figures: Figures
    model: Model
    sqrt_n: SqrtN
    bottleneck: Bottleneck
    ssa: Ssa
    platoon_calibration: PlatoonCalibration
    trajectory_calibration: TrajectoryCalibration
    sensitivity: Sensitivity
    batch_size: int = 250
    reader: Reader = field(default_factory=Reader)
    segments: Segments = field(default_factory=Segments)
    adf: Adf = field(default_factory=Adf)
    ou_robust: OuRobust = field(default_factory=OuRobust)
    tau_models: TauModels = field(default_factory=TauModels)
    prediction: Prediction = field(default_factory=Prediction)

    @classmethod
    def from_config(cls, config: Mapping[str, Any]) -> Settings:
        """The settings of a validated config (``None`` entries already dropped)."""
        return from_params(cls, config)

    # ------------------------------------------------------------------ readers
    def read_settings(self, dataset: str, run: str | None = None) -> ReadSettings:
        """The reader settings of one run file of a data set (:func:`read_settings`)."""
        return read_settings(self.reader, self.datasets[dataset], self.dt_s, run)

    def segment_params(self, dataset: str) -> Segments | None:
        """The oscillation-interval settings of a ``segments: oscillation`` data set."""
        return self.segments if self.datasets[dataset].segments != "none" else None


def read_settings(reader: Reader, ds: Dataset, dt_s: float, run: str | None = None) -> ReadSettings:
    """The reader settings of one run file: ``reader.*`` with the data set's ``reader: {...}``
    over it, the OpenACC keys of the data set and the run's ``time_windows_s`` entry
    (``run=None``: the data set's, without a window). Only the limits and options the
    config sets are listed (the others are the reader's defaults)."""
    merged = to_params(reader)
    merged.update(to_params(ds.reader))
    on_bad_input = str(merged.pop("on_bad_input"))
    reader_opts = {k: merged.pop(k) for k in READER_OPTION_KEYS if k in merged}
    merged["dt_s"] = dt_s
    opts: dict[str, Any] = {}
    if ds.format == "openacc":
        given = to_params(ds)
        opts = {k: given[k] for k in OPENACC_OPTIONS if k in given}
        window = ds.time_windows_s.get(run) if run is not None else None
        if window is not None:
            opts["time_window_s"] = list(window)
        chosen = ds.vehicles_by_run.get(run) if run is not None else None
        if chosen is not None:  # this file's own vehicles (over the data set's)
            opts["vehicles"] = list(chosen)
    opts.update(reader_opts)
    return ReadSettings(ds.format, merged, opts, on_bad_input)


def keep_pieces(ds: Dataset) -> str:
    """``keep_pieces`` of a data set: ``longest`` (the default) or ``all``."""
    return ds.reader.keep_pieces or "longest"

"""Readers of raw car-following trajectories into the canonical tidy table.

Every reader ends with :func:`validate_canonical`, so every dataset reaches the science
modules in one shape (``docs/DESIGN.md``, "The canonical trajectory table"):

=============  ========  ==============================================================
column         dtype     meaning
=============  ========  ==============================================================
``run``        str       run identifier (:func:`run_name` of the file for pairs/openacc)
``vehicle``    int64     platoon order, 1 = leader, 2 = its follower, ...
``time_s``     float64   time since the run's first sample, on a constant grid of ``dt_s``
``position_m`` float64   position along the road, one reference point for the whole run
``speed_mps``  float64   speed
=============  ========  ==============================================================

sorted by ``vehicle`` then ``time_s``; all vehicles share one time grid. The paper's data
are sampled every ``dt = 0.1 s`` (section 3.1; ``t = m dt`` below eq. 6; the finite
difference ``xi_n(t) = (tau_n(t) - tau_n(t - dt)) / dt`` of section 3.3), which is the
default :class:`ReaderLimits`; the spacing ``d_n(t) = x_{n-1}(t) - x_n(t)`` (below eq. 6)
is what the platoon order ``vehicle`` and ``position_m`` are defined for.

Formats
-------
``tidy`` (:func:`read_tidy`) — the user's own data. A comma-separated UTF-8 file (a BOM is
    accepted), one header row, one file per run::

        run,vehicle,time_s,position_m,speed_mps
        exp1,1,0.0,125.30,12.41
        exp1,1,0.1,126.54,12.43
        ...
        exp1,2,0.0,104.88,12.02

    * ``run`` — any text, the same on every row of the file;
    * ``vehicle`` — integer platoon position, ``1`` = leader, ``2`` = its follower, ... ,
      numbered ``1..N`` without holes (a follower's leader is ``vehicle - 1``);
    * ``time_s`` — seconds, any origin (it is rebased so that the run's first sample is 0),
      every vehicle sampled at ``dt_s`` on the same grid; whole missing samples are allowed
      up to ``max_gap_s`` and are filled by linear interpolation;
    * ``position_m`` — metres along the road, increasing in the direction of travel, the
      same reference point for all vehicles (so the leader has the largest position);
    * ``speed_mps`` — metres per second, ``0 <= v <= max_speed_mps``.

    Extra columns are accepted and dropped; rows may come in any vehicle order but, within
    a vehicle, in time order (time going backwards is an error, not silently sorted).
    Blank lines are ignored. The column name ``_source_line`` is reserved.
``pairs`` (:func:`read_pairs`) — the Punzo, Zheng & Montanino (2021) leader-follower
    files ``dataVehicle<ID>.txt`` (Hefei): 6 whitespace-separated columns, no header:
    frame index (units of ``dt_s``), leader position, follower position, leader speed,
    follower speed, leader length. Vehicle 1 = leader, 2 = follower;
    ``time_s = (frame - first frame) * dt_s``; ``run`` = :func:`run_name` of the file.
``openacc`` (:func:`read_openacc`) — JRC OpenACC platoon CSVs (plain or gzip): metadata
    rows, then a header starting with ``Time``; columns by name with the platoon position
    as suffix. See :func:`read_openacc` for the position construction.
NGSIM (:func:`read_ngsim`) — vehicle trajectories of a freeway section, not a platoon
    table: it returns ``vehicle_id, lane, time_s, position_m, speed_mps``.

Choices (documented here because the paper does not fix them)
--------------------------------------------------------------
* A *gap* is the step between two consecutive samples of a vehicle; a step of ``k*dt_s``
  (``k >= 2``, i.e. ``k - 1`` whole missing samples) is filled by linear interpolation of
  position and speed when ``k*dt_s <= max_gap_s``, otherwise it is an error. A *median*
  step other than ``dt_s`` (e.g. 0.2 s or 0.04 s sampling) is an error, never resampled.
* The follower-ahead check fails where ``position(n-1) - position(n) <= -spacing_tol_m``
  (with the default 0: a follower level with or ahead of its leader).
* OpenACC ``Lat/Lon`` are radians per the JRC notes; a file whose values exceed the
  radian range (``|lat| > pi/2`` or ``|lon| > pi``) is rejected as "degrees" unless the
  caller says ``latlon_unit="deg"``. The shipped ZalaZone files *do* store degrees (their
  E/N agree with Lat/Lon read as degrees to < 0.5 m), so they need ``latlon_unit="deg"``.
  Lat/Lon are checked, not used: positions come from the ENU columns.
* OpenACC ``IVS<i>`` equals the straight-line ENU distance between the antennas of i and
  i+1 minus a per-pair constant (bumper-to-bumper correction) to < 1 cm in every shipped
  file; :func:`openacc_ivs_check` therefore measures how well a position method
  reproduces the GNSS geometry. The default position method is ``"path"`` (GNSS fixes
  projected on the platoon's path, fused with the Doppler speed): its spacing tracks IVS
  to about 0.1 m (std) on the Vicolungo human runs, where integrating the speed alone
  (``"speed"``) drifts by 7-34 m (std) and even puts followers ahead of their leaders.
* The OpenACC vehicle-specification CSVs carry no vehicle lengths, so no length is read.
* GNSS-like speeds: a speed in ``[-negative_speed_tol_mps, 0)`` (default 0.5 m/s; a
  receiver at standstill reports -0.02 m/s) is set to 0 and counted
  (``attrs["zeroed_speeds"]``); below it the file is refused.
* A *stationary pair* (a queue at a signal) is one whose leader's mean speed over the run
  is below ``stationary_speed_mps`` (default 1 m/s): flagged at ingest
  (``attrs["stationary_pairs"]``, the ``stationary`` column of track pieces) and counted.
* Faults cost only what they touch: ``split_at_gaps`` (tidy, pairs, OpenACC) cuts a run
  around a gap longer than ``max_gap_s`` (and an OpenACC GNSS dropout longer than
  ``max_position_gap_s``) and keeps every piece of at least ``min_duration_s``; an
  OpenACC vehicle missing from the file keeps the pairs ahead of it. NGSIM exports:
  :mod:`wavetime.io.ngsim_tracks` (periods, locations, and every real-export fault by
  rule under ``on_bad_input``).
* Every refusal carries a reason code (:class:`wavetime.errors.Reason`); a refusal
  carried in metadata ends with it (``[reason: gap_too_long]``) and the summaries count
  by it (:func:`rejection_reason`), never by the message text.

Every bad input raises :class:`wavetime.errors.WavetimeInputError` whose message names the
file, the line (1-based, as in a text editor) or column, what was found and what was
expected.
"""

from __future__ import annotations

from ._shared import (
    CANONICAL_COLUMNS,
    FT_TO_M,
    LINE_COLUMN,
    NGSIM_COLUMNS,
    NGSIM_FRAME_S,
    ReaderLimits,
    run_name,
)
from .dispatch import (
    empty_canonical,
    read_or_reject,
    read_trajectories,
    rejection_counts,
    rejection_reason,
    rejection_summary,
)
from .highd import HIGHD_FRAME_RATE_HZ, read_highd
from .ngsim import TRACK_COLUMNS, read_ngsim
from .ngsim_tracks import PERIOD_TOLERANCE_MS, read_ngsim_tracks
from .openacc import openacc_ivs_check, openacc_metadata, read_openacc
from .pairs import read_pairs
from .pairs_from_tracks import TrackPieces, pairs_from_tracks, platoons_from_tracks
from .tidy import read_tidy
from .validate import validate_canonical

__all__ = [
    "CANONICAL_COLUMNS",
    "NGSIM_COLUMNS",
    "ReaderLimits",
    "read_tidy",
    "read_pairs",
    "read_openacc",
    "openacc_metadata",
    "openacc_ivs_check",
    "read_ngsim",
    "read_ngsim_tracks",
    "TRACK_COLUMNS",
    "PERIOD_TOLERANCE_MS",
    "TrackPieces",
    "read_highd",
    "HIGHD_FRAME_RATE_HZ",
    "pairs_from_tracks",
    "platoons_from_tracks",
    "read_trajectories",
    "validate_canonical",
    # also public (used by the workflow and tests)
    "LINE_COLUMN",
    "FT_TO_M",
    "NGSIM_FRAME_S",
    "empty_canonical",
    "read_or_reject",
    "rejection_counts",
    "rejection_reason",
    "rejection_summary",
    "run_name",
]

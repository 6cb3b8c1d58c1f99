"""Synthetic NGSIM trajectory files built from Newell's rule (eq. 1), with cut-ins.

For the tests, the benchmark and the workflow's end-to-end test of ``format: ngsim``: a
freeway section of ``section_m`` metres with several lanes, every vehicle in the NGSIM
layout (feet, ft/s, 0.1-s frames), and the truth needed to check the pairing and a Newell
calibration.

Construction
------------
* **Lane leaders.** Lane ``l`` has a virtual head vehicle with speed
  ``V_l(s) = v_l + A sin(2 pi s / P + phi_l)`` and position ``X_l(s)``, its exact integral
  with ``X_l(0) = 0``; ``v_l``, ``phi_l`` vary by lane (drawn from ``seed``).
* **Followers** obey Newell's rule exactly (eq. 1 with constant ``tau, w``):
  ``x_n(t) = x_{n-1}(t - tau) - w tau``, i.e. ``x_n(t) = X_l(t - n tau) - n w tau`` and
  speed ``V_l(t - n tau)``, for ``n = 0 .. n_per_lane - 1``. A vehicle is recorded (one
  row per frame) while ``0 <= x <= section_m``, as NGSIM records only the study section.
* **Cut-ins.** ``n_cutins`` times a vehicle ``c`` of lane ``A`` changes, at frame ``k_c``,
  into the gap between two vehicles ``a`` (ahead) and ``b`` of an adjacent lane ``B``; from
  then on ``x_c(t) = m(t) + delta exp(-(t - t_c) / 3 s)`` with ``m`` the gap's midpoint and
  ``delta = x_c(t_c) - m(t_c)`` (position continuous at the lane change, ``|delta| <=
  4 m``, so ``c`` stays at least ~4 m from both). The cut-in changes ``b``'s leader
  (``a -> c``), and ``c``'s leaving changes the leader of its old follower in ``A``
  (a lane change out). Every vehicle takes part in at most one event; ``c``'s new pairs
  are *not* Newell pairs (the others stay exact).
* **NGSIM columns** (classic order ``Vehicle_ID, Frame_ID, Total_Frames, Global_Time,
  Local_X, Local_Y, Global_X, Global_Y, v_Length, v_Width, v_Class, v_Vel, v_Acc, Lane_ID,
  Preceding, Following, Space_Hdwy, Time_Hdwy``): ``Local_Y = x / 0.3048`` ft (3 decimals),
  ``v_Vel = speed / 0.3048`` ft/s (3 decimals); ``Preceding`` / ``Following`` are the ids of
  the next vehicle ahead / behind in the same lane at that frame (0 = none), exactly as
  NGSIM defines them; ids are numbered by first frame (then lane). Frames start at
  ``first_frame``.

:func:`write_ngsim` writes the rows in the ``classic`` (CSV with header), ``dot``
(data.transportation.gov CSV) or ``headerless`` (whitespace ``trajectories-*.txt``) layout,
all of which :func:`wavetime.io.read_ngsim_tracks` reads.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from .errors import input_error

__all__ = ["SyntheticNgsim", "synthetic_ngsim", "write_ngsim", "NGSIM_CLASSIC_COLUMNS"]

_WHERE = "wavetime.synthetic_ngsim"
_FT = 0.3048
_DT = 0.1
_CUT_DECAY_S = 3.0
_CUT_MAX_DELTA_M = 4.0

NGSIM_CLASSIC_COLUMNS = (
    "Vehicle_ID",
    "Frame_ID",
    "Total_Frames",
    "Global_Time",
    "Local_X",
    "Local_Y",
    "Global_X",
    "Global_Y",
    "v_Length",
    "v_Width",
    "v_Class",
    "v_Vel",
    "v_Acc",
    "Lane_ID",
    "Preceding",
    "Following",
    "Space_Hdwy",
    "Time_Hdwy",
)
_DOT_COLUMNS = (
    *NGSIM_CLASSIC_COLUMNS[:14],
    "O_Zone",
    "D_Zone",
    "Int_ID",
    "Section_ID",
    "Direction",
    "Movement",
    "Preceding",
    "Following",
    "Space_Headway",
    "Time_Headway",
    "Location",
)


@dataclass(frozen=True)
class SyntheticNgsim:
    """A synthetic NGSIM file's rows and its truth.

    Attributes
    ----------
    rows
        :data:`NGSIM_CLASSIC_COLUMNS` (feet, ft/s), sorted by ``Vehicle_ID, Frame_ID``.
    vehicles
        One row per vehicle: ``vehicle_id, lane`` (its first lane), ``n`` (its index in
        the lane's Newell chain), ``cut_in_frame`` (-1 if it never changes lane),
        ``to_lane``.
    params
        The generating parameters (``tau_s, w_mps`` ...).
    """

    rows: pd.DataFrame
    vehicles: pd.DataFrame
    params: dict[str, Any] = field(default_factory=dict)

    def newell_pairs(self) -> list[tuple[int, int]]:
        """``(leader_id, follower_id)`` of consecutive chain vehicles untouched by any event."""
        v = self.vehicles
        clean = v.loc[v["cut_in_frame"] < 0]
        touched = set(self.params.get("touched", ()))
        ids = {(int(r.lane), int(r.n)): int(r.vehicle_id) for r in v.itertuples()}
        out = []
        for r in clean.itertuples():
            lead = ids.get((int(r.lane), int(r.n) - 1))
            if lead is None or lead in touched or int(r.vehicle_id) in touched:
                continue
            out.append((lead, int(r.vehicle_id)))
        return out


class _Lane:
    """The analytic Newell chain of one lane."""

    def __init__(
        self, v_mean: float, amp: float, period: float, phase: float, tau: float, w: float
    ):
        self.v, self.a, self.p, self.phi, self.tau, self.w = v_mean, amp, period, phase, tau, w

    def head_x(self, s: np.ndarray) -> np.ndarray:
        k = 2 * np.pi / self.p
        return self.v * s - self.a / k * (np.cos(k * s + self.phi) - np.cos(self.phi))

    def head_v(self, s: np.ndarray) -> np.ndarray:
        return self.v + self.a * np.sin(2 * np.pi / self.p * s + self.phi)

    def x(self, n: np.ndarray | int, t: np.ndarray) -> np.ndarray:
        return self.head_x(t - n * self.tau) - n * self.w * self.tau

    def speed(self, n: np.ndarray | int, t: np.ndarray) -> np.ndarray:
        return self.head_v(t - n * self.tau)

    def frames(self, n: int, length: float) -> np.ndarray:
        """Frames (0-based) where chain vehicle ``n`` is inside ``[0, length]``."""
        slack = self.a * self.p / np.pi
        s_lo = (n * self.w * self.tau - slack) / self.v
        s_hi = (length + n * self.w * self.tau + slack) / self.v
        k = np.arange(
            max(0, int(np.floor((s_lo + n * self.tau) / _DT)) - 1),
            int(np.ceil((s_hi + n * self.tau) / _DT)) + 2,
        )
        x = self.x(n, k * _DT)
        return k[(x >= 0) & (x <= length)]


def synthetic_ngsim(
    *,
    n_per_lane: int = 185,
    lanes: tuple[int, ...] = (1, 2, 3),
    n_cutins: int = 20,
    tau_s: float = 1.2,
    w_mps: float = 5.0,
    section_m: float = 600.0,
    v_mean_mps: float = 12.0,
    amplitude_mps: float = 3.0,
    period_s: float = 60.0,
    first_frame: int = 12,
    seed: int = 0,
) -> SyntheticNgsim:
    """Build a synthetic NGSIM section (module docstring).

    About ``len(lanes) * (n_per_lane - 1)`` leader-follower pairs, each recorded for about
    ``(section_m - spacing) / speed`` (45-60 s with the defaults), minus the cut-in effects:
    the defaults give about 500 pairs of at least 30 s.

    Parameters
    ----------
    n_per_lane
        Vehicles per lane (>= 2).
    lanes
        ``Lane_ID`` values, adjacent lanes differing by 1.
    n_cutins
        Cut-in events wanted (fewer if no admissible gap is found in ``50 * n_cutins``
        tries).
    tau_s, w_mps
        Newell's ``tau`` (a whole number of frames) and ``w``.
    section_m, v_mean_mps, amplitude_mps, period_s
        Section length; the head vehicle's mean speed (lane ``l`` adds ``0.5 (l - 1)``
        m/s), speed amplitude (``< v_mean_mps``) and period.
    first_frame
        ``Frame_ID`` of the first frame.
    seed
        Seeds ``numpy.random.default_rng`` (phases, cut-in times and lanes).

    Returns
    -------
    SyntheticNgsim
    """
    if int(n_per_lane) < 2 or not lanes:
        raise input_error(_WHERE, "argument 'n_per_lane'", repr(n_per_lane), ">= 2, lanes given")
    if abs(tau_s / _DT - round(tau_s / _DT)) > 1e-9 or tau_s <= 0:
        raise input_error(_WHERE, "argument 'tau_s'", repr(tau_s), "a positive multiple of 0.1 s")
    if not 0 <= amplitude_mps < v_mean_mps:
        raise input_error(
            _WHERE, "argument 'amplitude_mps'", repr(amplitude_mps), "0 <= A < v_mean_mps"
        )
    rng = np.random.default_rng(seed)
    chains = {
        lane: _Lane(
            v_mean_mps + 0.5 * j,
            amplitude_mps,
            period_s,
            float(rng.uniform(0, 2 * np.pi)),
            tau_s,
            w_mps,
        )
        for j, lane in enumerate(lanes)
    }
    # every chain vehicle's frames (lane, n) -> frames
    frames = {
        (lane, n): chains[lane].frames(n, section_m) for lane in lanes for n in range(n_per_lane)
    }
    events = _cut_ins(chains, frames, lanes, n_cutins, section_m, rng)
    # assemble rows: lane, n (owner), frame, x, v
    parts = []
    cut = {e["c"]: e for e in events}
    for (lane, n), k in frames.items():
        ch = chains[lane]
        e = cut.get((lane, n))
        if e is not None:
            k = k[k < e["k"]]
        t = k * _DT
        parts.append((lane, n, np.full(k.size, lane), k, ch.x(n, t), ch.speed(n, t)))
        if e is not None:
            kk, x, v = _cut_in_track(chains, e, section_m)
            parts.append((lane, n, np.full(kk.size, e["to"]), kk, x, v))
    owner_lane = np.concatenate([np.full(p[3].size, p[0]) for p in parts])
    owner_n = np.concatenate([np.full(p[3].size, p[1]) for p in parts])
    lane_col = np.concatenate([p[2] for p in parts])
    k_col = np.concatenate([p[3] for p in parts])
    x_col = np.concatenate([p[4] for p in parts])
    v_col = np.concatenate([p[5] for p in parts])
    # ids by first frame, then lane, then chain index
    owners = pd.DataFrame({"lane": owner_lane, "n": owner_n, "k": k_col})
    first = owners.groupby(["lane", "n"], sort=True)["k"].min().reset_index()
    first = first.sort_values(["k", "lane", "n"], kind="stable").reset_index(drop=True)
    first["vehicle_id"] = np.arange(1, len(first) + 1)
    id_of = {(int(a), int(b)): int(i) for a, b, i in first[["lane", "n", "vehicle_id"]].to_numpy()}
    width = max(lanes) + 1
    code = owner_lane * (n_per_lane + 1) * width + owner_n
    lut = {a * (n_per_lane + 1) * width + b: i for (a, b), i in id_of.items()}
    keys = np.array(sorted(lut))
    vid = np.array([lut[k] for k in keys])[np.searchsorted(keys, code)]
    rows = _ngsim_rows(vid, lane_col, k_col, x_col, v_col, first_frame)
    cut_frame = {id_of[e["c"]]: (e["k"] + first_frame, e["to"]) for e in events}
    vehicles = first.loc[:, ["vehicle_id", "lane", "n"]].copy()
    vehicles["cut_in_frame"] = [cut_frame.get(int(i), (-1, 0))[0] for i in vehicles["vehicle_id"]]
    vehicles["to_lane"] = [cut_frame.get(int(i), (-1, 0))[1] for i in vehicles["vehicle_id"]]
    touched = sorted(
        {id_of[e[r]] for e in events for r in ("c", "a", "b", "c_prev", "c_next") if e[r] in id_of}
    )
    params = {
        "tau_s": tau_s,
        "w_mps": w_mps,
        "section_m": section_m,
        "lanes": list(lanes),
        "n_per_lane": int(n_per_lane),
        "n_cutins": len(events),
        "seed": seed,
        "first_frame": first_frame,
        "touched": touched,
    }
    return SyntheticNgsim(rows, vehicles.reset_index(drop=True), params)


def _cut_ins(
    chains: dict[int, _Lane],
    frames: dict[tuple[int, int], np.ndarray],
    lanes: tuple[int, ...],
    n_cutins: int,
    section_m: float,
    rng: np.random.Generator,
) -> list[dict[str, Any]]:
    """Choose admissible cut-in events (module docstring); deterministic given ``rng``."""
    n_per_lane = 1 + max(n for _, n in frames)
    last_frame = max(int(k[-1]) for k in frames.values() if k.size)
    used: set[tuple[int, int]] = set()
    events: list[dict[str, Any]] = []
    for _ in range(50 * int(n_cutins)):
        if len(events) >= n_cutins or len(lanes) < 2:
            break
        a_lane = int(rng.choice(lanes))
        b_choices = [b for b in lanes if abs(b - a_lane) == 1]
        if not b_choices:
            continue
        b_lane = int(rng.choice(b_choices))
        k_c = int(rng.integers(0, last_frame))
        t_c = k_c * _DT
        nb = np.arange(n_per_lane)
        xb = chains[b_lane].x(nb, np.full(n_per_lane, t_c))
        xa = chains[a_lane].x(nb, np.full(n_per_lane, t_c))
        mids = 0.5 * (xb[:-1] + xb[1:])
        ok_gap = (xb[1:] >= 0) & (mids > 0.3 * section_m) & (mids < 0.6 * section_m)
        for j in np.flatnonzero(ok_gap):
            m_dist = np.abs(xa - mids[j])
            c = int(np.argmin(m_dist))
            if m_dist[c] > _CUT_MAX_DELTA_M or not 0 < xa[c] < section_m:
                continue
            roles = {
                "c": (a_lane, c),
                "a": (b_lane, int(j)),
                "b": (b_lane, int(j) + 1),
                "c_prev": (a_lane, c - 1),
                "c_next": (a_lane, c + 1),
            }
            if any(r in used for r in roles.values()):
                continue
            used.update(roles.values())
            events.append({**roles, "k": k_c, "to": b_lane, "delta": float(xa[c] - mids[j])})
            break
    return events


def _cut_in_track(
    chains: dict[int, _Lane], e: dict[str, Any], section_m: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Frames, positions and speeds of the cutting vehicle from its lane change on."""
    ch = chains[e["to"]]
    na, nb = e["a"][1], e["b"][1]
    k = np.arange(e["k"], e["k"] + int(4 * section_m / (ch.v - ch.a) / _DT) + 10)
    t = k * _DT
    decay = np.exp(-(t - t[0]) / _CUT_DECAY_S)
    x = 0.5 * (ch.x(na, t) + ch.x(nb, t)) + e["delta"] * decay
    v = 0.5 * (ch.speed(na, t) + ch.speed(nb, t)) - e["delta"] / _CUT_DECAY_S * decay
    inside = x <= section_m
    stop = int(np.argmin(inside)) if not inside.all() else inside.size
    return k[:stop], x[:stop], v[:stop]


def _ngsim_rows(
    vid: np.ndarray,
    lane: np.ndarray,
    k: np.ndarray,
    x: np.ndarray,
    v: np.ndarray,
    first_frame: int,
) -> pd.DataFrame:
    """The 18 classic columns; ``Preceding/Following`` from the per-frame lane order."""
    y_ft = np.round(x / _FT, 3)
    v_ft = np.round(v / _FT, 3)
    n = vid.size
    # per (frame, lane), vehicles by position: the next one ahead is the Preceding
    o = np.lexsort((y_ft, lane, k))
    same = np.zeros(n, dtype=bool)
    same[:-1] = (k[o][1:] == k[o][:-1]) & (lane[o][1:] == lane[o][:-1])
    prec = np.zeros(n, dtype=np.int64)
    foll = np.zeros(n, dtype=np.int64)
    prec[o[:-1][same[:-1]]] = vid[o[1:][same[:-1]]]
    foll[o[1:][same[:-1]]] = vid[o[:-1][same[:-1]]]
    space = np.zeros(n)
    space[o[:-1][same[:-1]]] = y_ft[o[1:][same[:-1]]] - y_ft[o[:-1][same[:-1]]]
    with np.errstate(divide="ignore", invalid="ignore"):
        thw = np.where((prec > 0) & (v_ft > 0), space / v_ft, 9999.99)
    r = np.lexsort((k, vid))
    vid, lane, k, y_ft, v_ft = vid[r], lane[r], k[r], y_ft[r], v_ft[r]
    prec, foll, space, thw = prec[r], foll[r], space[r], thw[r]
    new = np.r_[True, vid[1:] != vid[:-1]]
    acc = np.r_[0.0, np.diff(v_ft) / _DT]
    acc[new] = 0.0
    total = np.bincount(vid)[vid]
    local_x = 12.0 * (lane - 0.5)
    return pd.DataFrame(
        {
            "Vehicle_ID": vid,
            "Frame_ID": k + first_frame,
            "Total_Frames": total,
            "Global_Time": 1118846980200 + 100 * k,
            "Local_X": local_x,
            "Local_Y": y_ft,
            "Global_X": np.round(6042842.0 + 0.6 * local_x - 0.8 * y_ft, 3),
            "Global_Y": np.round(2133050.0 + 0.8 * local_x + 0.6 * y_ft, 3),
            "v_Length": 15.0,
            "v_Width": 6.0,
            "v_Class": 2,
            "v_Vel": v_ft,
            "v_Acc": np.round(acc, 3),
            "Lane_ID": lane,
            "Preceding": prec,
            "Following": foll,
            "Space_Hdwy": np.round(space, 3),
            "Time_Hdwy": np.round(thw, 2),
        }
    )


def write_ngsim(
    data: SyntheticNgsim | pd.DataFrame, path: str | Path, layout: str = "classic"
) -> Path:
    """Write synthetic NGSIM rows in one of the layouts :func:`read_ngsim_tracks` reads.

    Parameters
    ----------
    data
        A :class:`SyntheticNgsim` or its ``rows``.
    path
        The output file (gzip if it ends in ``.gz``).
    layout
        ``"classic"`` (CSV, classic header), ``"dot"`` (data.transportation.gov CSV: extra
        zone columns, ``Space_Headway``/``Time_Headway``, ``Location``) or
        ``"headerless"`` (whitespace-separated, the 18 classic columns, no header).

    Returns
    -------
    pathlib.Path
        ``path``.
    """
    rows = data.rows if isinstance(data, SyntheticNgsim) else data
    p = Path(path)
    comp = "gzip" if p.name.endswith(".gz") else None
    if layout == "classic":
        rows.to_csv(p, index=False, compression=comp, lineterminator="\n")
    elif layout == "dot":
        out = rows.rename(
            columns={
                "Space_Hdwy": "Space_Headway",
                "Time_Hdwy": "Time_Headway",
                "v_Length": "v_length",
            }
        )
        for c, val in (("O_Zone", 0), ("D_Zone", 0), ("Int_ID", 0), ("Section_ID", 0)):
            out[c] = val
        out["Direction"] = 2
        out["Movement"] = 1
        out["Location"] = "us-101"
        names = [c if c != "v_Length" else "v_length" for c in _DOT_COLUMNS]
        out.loc[:, names].to_csv(p, index=False, compression=comp, lineterminator="\n")
    elif layout == "headerless":
        rows.to_csv(p, index=False, header=False, sep=" ", compression=comp, lineterminator="\n")
    else:
        raise input_error(
            _WHERE, "argument 'layout'", repr(layout), "'classic', 'dot' or 'headerless'"
        )
    return p

"""Synthetic platoons built from the paper's own definitions (section 2, eq. 4-5 and eq. 7).

Used by the tests (known truth) and, later, by an end-to-end run of the workflow on a tidy CSV.

Construction (every vehicle on a fine grid ``fine_dt_s``, then sampled at ``dt_s``)
------------------------------------------------------------------------------------
* **Leader** (vehicle 1): speed ``v(t) = v0 + Σ_j A_j sin(2π t / T_j + φ_j)``, positions its
  exact integral; the amplitudes must keep ``v > 0``.
* **ξₙ** of every follower: the Vasicek/OU process of eq. 7 drawn with its exact AR(1)
  transition (eq. 11-12) on the fine grid, from the stationary law N(μ, σ²/(2α)).
* **τ̃ₙ(t) = τ̃ₙ(0) + ∫₀ᵗ ξₙ ds**, the integral by the trapezoid rule on the fine grid (error
  O(fine_dt²), far below anything the estimators resolve). This does not use the
  integrated-OU transition of :mod:`wavetime.stats.integrated_ou`, so the two check each other.
* **Follower** (eq. 4-5, Fig. 1): ``xₙ(t) = x_{n-1}(t − τ̃ₙ(t)) − w·τ̃ₙ(t)``, the predecessor
  linearly interpolated on the *fine* grid (error ``a·fine_dt²/8``, a few µm·s⁻² × 1e-4).
  The grid starts ``warmup_s`` before ``t = 0`` so that ``t − τ̃`` stays inside it; the
  output is cropped to ``[0, duration_s]``.
* **τ̃ mean-reverting (``kappa`` > 0):** ξₙ and τ̃ₙ are instead the state (u, y) of the OUF /
  CAR(2) process of :mod:`wavetime.tau_models` (du = −(α+κ)u dt − ακ y dt + σ dW, dy = u dt),
  drawn with its exact (Van Loan) transition on the fine grid from the stationary law, and
  τ̃ₙ = ``tau0_s`` + y (``mu`` must be 0).
* **Speeds** are the centred differences (``numpy.gradient``) of the *output* positions on
  the ``dt_s`` grid, so they are consistent with the processed positions; or, with
  ``speed_noise_mps`` set, as a GNSS receiver reports them (Doppler): the true speed (centred
  differences on the fine grid, before any processing) plus white noise of that std drawn
  independently of the position noise, clipped at 0 (never negative).
* **Processing options**, applied in this order to the ``dt_s`` positions of every vehicle:
  white Gaussian noise of std ``position_noise_m``; then a centred moving average over
  ``smooth_s`` seconds (``2·round(smooth_s/(2 dt)) + 1`` samples, computed before cropping
  so that no window is truncated).

:func:`synthetic_platoon` returns one run (a leader and ``n_followers`` followers, each
following the previous one); :func:`synthetic_pairs` returns independent leader–follower
pairs, one run each. :func:`write_tidy_csv` writes a run in the tidy layout that
:func:`wavetime.io.read_tidy` reads.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from .errors import input_error

__all__ = ["SyntheticRun", "synthetic_platoon", "synthetic_pairs", "write_tidy_csv"]

_WHERE = "wavetime.synthetic"


@dataclass(frozen=True)
class SyntheticRun:
    """A synthetic run and its truth.

    Attributes
    ----------
    trajectories
        The canonical long table ``run, vehicle, time_s, position_m, speed_mps`` (vehicle 1 =
        leader), sorted by vehicle then time, ``time_s = k·dt_s``.
    truth
        ``run, vehicle, time_s, tau_tilde_s, xi``: the true τ̃ₙ and ξₙ of every follower
        (``vehicle`` = follower) on the same grid.
    params
        The generating parameters.
    """

    trajectories: pd.DataFrame
    truth: pd.DataFrame
    params: dict[str, Any] = field(default_factory=dict)


def _check_positive(name: str, value: float) -> float:
    v = float(value)
    if not (np.isfinite(v) and v > 0):
        raise input_error(_WHERE, f"argument '{name}'", repr(value), "a finite value > 0")
    return v


def _ou_fine(
    rng: np.random.Generator, n: int, alpha: float, mu: float, sigma: float, h: float
) -> np.ndarray:
    """Exact AR(1) draw of the OU of eq. 7 on a grid of step ``h`` (eq. 11-12), stationary start."""
    e = float(np.exp(-alpha * h))
    sd = sigma * float(np.sqrt(-np.expm1(-2.0 * alpha * h) / (2.0 * alpha)))
    z = rng.standard_normal(n)
    out = np.empty(n)
    out[0] = mu + sigma / np.sqrt(2.0 * alpha) * z[0]
    from scipy.signal import lfilter  # lazy: scipy.signal costs ~0.6 s to import

    inc = np.concatenate(([out[0] - mu], sd * z[1:]))
    out = mu + lfilter([1.0], [1.0, -e], inc)
    return np.asarray(out, dtype=float)


def _leader(
    t: np.ndarray, v0: float, amps: Sequence[float], periods: Sequence[float], phases: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    v = np.full(t.shape, v0)
    x = v0 * t
    for a, p, ph in zip(amps, periods, phases, strict=True):
        om = 2.0 * np.pi / p
        v = v + a * np.sin(om * t + ph)
        x = x + a / om * (np.cos(ph) - np.cos(om * t + ph))
    return x, v


def _moving_average(x: np.ndarray, n_w: int) -> np.ndarray:
    c = np.concatenate(([0.0], np.cumsum(x)))
    out = np.full(x.shape, np.nan)
    half = n_w // 2
    out[half : x.size - half] = (c[n_w:] - c[:-n_w]) / n_w
    return out


def _leader_profile(
    v0_mps: float, amplitudes_mps: Sequence[float], periods_s: Sequence[float]
) -> tuple[list[float], list[float]]:
    """The leader's sine amplitudes and periods, checked: as many of each, ``v0 > Σ |A_j|``."""
    amps = [float(a) for a in amplitudes_mps]
    pers = [float(p) for p in periods_s]
    if len(amps) != len(pers) or v0_mps <= sum(abs(a) for a in amps):
        raise input_error(
            _WHERE,
            "leader speed profile",
            f"v0={v0_mps}, amplitudes={amps}, periods={pers}",
            "as many periods as amplitudes and v0 > sum |A_j| (positive speeds)",
        )
    return amps, pers


def _per_follower(name: str, value: float | Sequence[float], nf: int) -> list[float]:
    """One value per follower: a scalar repeated ``nf`` times, or a sequence of ``nf`` values."""
    if isinstance(value, (int, float, np.floating, np.integer)):
        vals = [float(value)] * nf
    else:
        vals = [float(v) for v in value]
    if len(vals) != nf:
        raise input_error(
            _WHERE, f"argument '{name}'", f"{len(vals)} values", f"one or {nf} values"
        )
    return vals


def _ouf_fine(
    rng: np.random.Generator, n: int, alpha: float, kappa: float, sigma: float, h: float
) -> tuple[np.ndarray, np.ndarray]:
    """Exact draw of the OUF state (y, u) on a grid of step ``h``, stationary start."""
    # lazy: wavetime.tau_models loads only for an OUF truth
    from .tau_models.family import stationary_cov, transition

    rates = (alpha * kappa, alpha + kappa)
    f, q = transition("ouf", rates, sigma, h)
    root = np.linalg.cholesky(q + 1e-30 * np.eye(2))
    eta = rng.standard_normal((n, 2)) @ root.T
    eta[0] = rng.standard_normal(2) @ np.linalg.cholesky(stationary_cov("ouf", rates, sigma)).T
    y = np.empty(n)
    u = np.empty(n)
    y0, u0 = float(eta[0, 0]), float(eta[0, 1])
    f00, f01, f10, f11 = (float(v) for v in f.ravel())
    y[0], u[0] = y0, u0
    for k in range(1, n):
        y0, u0 = f00 * y0 + f01 * u0 + eta[k, 0], f10 * y0 + f11 * u0 + eta[k, 1]
        y[k], u[k] = y0, u0
    return y, u


def _follower_fine(
    tf: np.ndarray,
    x_prev: np.ndarray,
    xi: np.ndarray,
    tau0: float,
    n_pre: int,
    start: int,
    h: float,
    w_mps: float,
    warm_per: float,
    who: str,
    y_fine: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """A follower on the fine grid ``tf``: its positions (eq. 4-5, NaN before ``start``) and τ̃.

    τ̃ = ``tau0`` + the trapezoid integral of ``xi`` from ``t = 0`` (index ``n_pre``); the
    predecessor ``x_prev`` is interpolated linearly. τ̃ must stay in ``(0.05, warm_per - 1)`` s
    from ``start`` on, else an error naming ``who``.
    """
    if y_fine is None:
        integ = np.concatenate(([0.0], np.cumsum(0.5 * (xi[1:] + xi[:-1]) * h)))
        tau = tau0 + integ - integ[n_pre]
    else:  # τ̃ given (OUF): tau0 is its mean
        tau = tau0 + y_fine
    seg = slice(start, None)
    lo, hi = float(np.min(tau[seg])), float(np.max(tau[seg]))
    if lo <= 0.05 or hi >= warm_per - 1.0:
        raise input_error(
            _WHERE,
            who,
            f"tau_tilde in [{lo:.3g}, {hi:.3g}] s",
            f"(0.05, {warm_per - 1.0:.3g}) s: use a larger tau0_s, a shorter record "
            "or another seed",
        )
    xf = np.full(tf.size, np.nan)
    xf[seg] = np.interp(tf[seg] - tau[seg], tf, x_prev) - w_mps * tau[seg]
    return xf, tau


def _vehicle_table(
    run: str,
    vehicle: int,
    t_out: np.ndarray,
    x_dt: np.ndarray,
    dt: float,
    half_w: int,
    position_noise_m: float,
    rng_noise: np.random.Generator,
    doppler: tuple[np.ndarray, float, np.random.Generator] | None = None,
) -> pd.DataFrame:
    """One vehicle's canonical rows from its ``dt``-sampled positions (with the smoothing margin).

    The processing options in order: noise of std ``position_noise_m`` (drawn from
    ``rng_noise``), a centred moving average of ``2 half_w + 1`` samples, the crop to ``t_out``;
    speeds are the centred differences of the result.
    """
    n_out = t_out.size
    x = x_dt.copy()
    if position_noise_m > 0:
        x = x + position_noise_m * rng_noise.standard_normal(x.size)
    if half_w > 0:
        x = _moving_average(x, 2 * half_w + 1)
    x = x[half_w : half_w + n_out]
    if doppler is None:
        speed = np.gradient(x, dt)
    else:  # GNSS Doppler: true speed + independent noise, never negative
        v_true, sd, rng_v = doppler
        speed = np.maximum(v_true + sd * rng_v.standard_normal(n_out), 0.0)
    return pd.DataFrame(
        {
            "run": run,
            "vehicle": np.full(n_out, vehicle, dtype=np.int64),
            "time_s": t_out,
            "position_m": x,
            "speed_mps": speed,
        }
    )


def _truth_table(
    run: str, vehicle: int, t_out: np.ndarray, tau: np.ndarray, xi: np.ndarray
) -> pd.DataFrame:
    """One follower's rows of :attr:`SyntheticRun.truth` (τ̃ and ξ on the output grid)."""
    return pd.DataFrame(
        {
            "run": run,
            "vehicle": np.full(t_out.size, vehicle, dtype=np.int64),
            "time_s": t_out,
            "tau_tilde_s": tau,
            "xi": xi,
        }
    )


def synthetic_platoon(
    *,
    n_followers: int = 1,
    duration_s: float = 300.0,
    dt_s: float = 0.1,
    fine_steps: int = 10,
    w_mps: float = 5.0,
    alpha: float | Sequence[float] = 0.5,
    mu: float | Sequence[float] = 0.0,
    sigma: float | Sequence[float] = 0.012,
    tau0_s: float | Sequence[float] = 2.0,
    v0_mps: float = 10.0,
    amplitudes_mps: Sequence[float] = (3.0, 1.0),
    periods_s: Sequence[float] = (90.0, 23.0),
    position_noise_m: float = 0.0,
    smooth_s: float = 0.0,
    kappa: float | Sequence[float] = 0.0,
    speed_noise_mps: float | None = None,
    x0_m: float = 1000.0,
    seed: int | np.random.SeedSequence = 0,
    run: str = "synthetic",
) -> SyntheticRun:
    """One synthetic platoon: a leader and followers whose ξₙ are OU processes (eq. 4-5, 7).

    Parameters
    ----------
    n_followers
        Number of followers; follower ``n`` follows vehicle ``n − 1``.
    duration_s, dt_s
        Record length and output sampling step [s] (0.1 s in the paper).
    fine_steps
        Fine-grid steps per ``dt_s`` for the OU draw, its integral and the interpolation.
    w_mps
        Wave speed ``w`` of every follower [m/s].
    alpha, mu, sigma
        OU parameters of eq. 7 (one value, or one per follower); α > 0 [1/s], σ > 0 [1/√s].
    tau0_s
        τ̃ₙ(0) [s] (one value or one per follower).
    v0_mps, amplitudes_mps, periods_s
        Leader speed ``v0 + Σ A_j sin(2π t/T_j + φ_j)`` with random phases; need
        ``v0 > Σ A_j``.
    position_noise_m
        Std of white Gaussian noise added to every output position [m] (0: none).
    smooth_s
        Span of a centred moving average of the (noisy) positions [s] (0: none).
    kappa
        τ̃'s mean-reversion rate κ [1/s] (one value or one per follower); 0 (default): the
        paper's model, ξ an OU and τ̃ its integral; > 0: (τ̃, ξ) an OUF with rates α, κ
        (module docstring; needs ``mu`` = 0; ``tau0_s`` is then τ̃'s mean).
    speed_noise_mps
        None (default): speeds are centred differences of the output positions; a number:
        GNSS Doppler speeds, the true speed plus independent noise of this std, clipped at 0.
    x0_m
        Leader position at ``t = 0`` [m].
    seed
        Seed (or ``SeedSequence``) of all random draws: phases, then one child per follower
        (ξ) and one for the noise.
    run
        The ``run`` label.

    Returns
    -------
    SyntheticRun
        Trajectories (canonical table), true τ̃ and ξ, parameters.

    Raises
    ------
    WavetimeInputError
        On bad arguments, or when a drawn τ̃ leaves ``(0.05 s, warm-up)`` (choose a larger
        ``tau0_s``, a shorter record or another seed).
    """
    nf = int(n_followers)
    if nf < 1:
        raise input_error(_WHERE, "argument 'n_followers'", repr(n_followers), "an integer >= 1")
    dur = _check_positive("duration_s", duration_s)
    dt = _check_positive("dt_s", dt_s)
    _check_positive("w_mps", w_mps)
    k_fine = int(fine_steps)
    if k_fine < 1:
        raise input_error(_WHERE, "argument 'fine_steps'", repr(fine_steps), "an integer >= 1")
    if not (position_noise_m >= 0 and smooth_s >= 0):
        raise input_error(
            _WHERE,
            "arguments 'position_noise_m', 'smooth_s'",
            f"{position_noise_m!r}, {smooth_s!r}",
            "values >= 0",
        )
    amps, pers = _leader_profile(v0_mps, amplitudes_mps, periods_s)
    alphas = _per_follower("alpha", alpha, nf)
    mus = _per_follower("mu", mu, nf)
    sigmas = _per_follower("sigma", sigma, nf)
    tau0s = _per_follower("tau0_s", tau0_s, nf)
    kappas = _per_follower("kappa", kappa, nf)
    for ka, mu_j in zip(kappas, mus, strict=True):
        if not (np.isfinite(ka) and ka >= 0 and (ka == 0 or mu_j == 0)):
            raise input_error(
                _WHERE, "argument 'kappa'", f"kappa={ka}, mu={mu_j}", "kappa >= 0, mu = 0 if > 0"
            )
    if speed_noise_mps is not None and not speed_noise_mps >= 0:
        raise input_error(
            _WHERE, "argument 'speed_noise_mps'", repr(speed_noise_mps), "None or a value >= 0"
        )
    for a, s, t0 in zip(alphas, sigmas, tau0s, strict=True):
        _check_positive("alpha", a)
        _check_positive("sigma", s)
        _check_positive("tau0_s", t0)

    ss = seed if isinstance(seed, np.random.SeedSequence) else np.random.SeedSequence(int(seed))
    children = ss.spawn(nf + 2)
    phases = np.random.default_rng(children[0]).uniform(0.0, 2.0 * np.pi, len(amps))

    h = dt / k_fine
    half_w = int(round(smooth_s / (2.0 * dt))) if smooth_s > 0 else 0
    margin = half_w * dt
    warm_per = max(tau0s) + 4.0
    warm = nf * warm_per + margin
    n_pre = int(np.ceil(warm / h))
    n_post = int(round((dur + margin) / h))
    tf = (np.arange(-n_pre, n_post + 1)) * h  # fine grid, t = 0 at index n_pre
    x_prev, _ = _leader(tf, float(v0_mps), amps, pers, phases)
    x_prev = x_prev + x0_m
    xs_fine = [x_prev]
    taus_fine = []
    xis_fine = []
    for j in range(nf):
        rng_j = np.random.default_rng(children[1 + j])
        y_fine = None
        if kappas[j] > 0:
            y_fine, xi = _ouf_fine(rng_j, tf.size, alphas[j], kappas[j], sigmas[j], h)
        else:
            xi = _ou_fine(rng_j, tf.size, alphas[j], mus[j], sigmas[j], h)
        start = max(n_pre - int(round((nf - j) * warm_per / h)), 0)
        who = f"follower {j + 2} (seed {ss.entropy})"
        xf, tau = _follower_fine(
            tf, x_prev, xi, tau0s[j], n_pre, start, h, w_mps, warm_per, who, y_fine
        )
        xs_fine.append(xf)
        taus_fine.append(tau)
        xis_fine.append(xi)
        x_prev = xf  # the next follower looks back only inside this follower's slice

    # sample at dt: indices of the fine grid on the dt grid, with the smoothing margin
    n_out = int(round(dur / dt)) + 1
    lo_i = n_pre - half_w * k_fine
    idx = lo_i + np.arange(n_out + 2 * half_w) * k_fine
    rng_noise = np.random.default_rng(children[-1])
    t_out = np.arange(n_out) * dt
    out_idx = n_pre + np.arange(n_out) * k_fine
    rng_speed = None if speed_noise_mps is None else np.random.default_rng(ss.spawn(1)[0])

    def doppler(xf: np.ndarray) -> tuple[np.ndarray, float, np.random.Generator] | None:
        if rng_speed is None or speed_noise_mps is None:
            return None
        v_true = np.gradient(xf, h)[out_idx]
        return v_true, float(speed_noise_mps), rng_speed

    traj = pd.concat(
        [
            _vehicle_table(
                run, v, t_out, xf[idx], dt, half_w, float(position_noise_m), rng_noise, doppler(xf)
            )
            for v, xf in enumerate(xs_fine, start=1)
        ],
        ignore_index=True,
    )
    truth = pd.concat(
        [
            _truth_table(run, j + 2, t_out, tau[out_idx], xi[out_idx])
            for j, (tau, xi) in enumerate(zip(taus_fine, xis_fine, strict=True))
        ],
        ignore_index=True,
    )
    params = {
        "n_followers": nf,
        "duration_s": dur,
        "dt_s": dt,
        "fine_steps": k_fine,
        "w_mps": float(w_mps),
        "alpha": alphas,
        "mu": mus,
        "sigma": sigmas,
        "tau0_s": tau0s,
        "kappa": kappas,
        "speed_noise_mps": speed_noise_mps,
        "position_noise_m": float(position_noise_m),
        "smooth_s": float(smooth_s),
        "seed": ss.entropy,
        "spawn_key": tuple(ss.spawn_key),
    }
    return SyntheticRun(traj, truth, params)


def synthetic_pairs(
    n_pairs: int, *, seed: int = 0, run_prefix: str = "pair", **kwargs: Any
) -> list[SyntheticRun]:
    """Independent leader–follower pairs, one run each (``n_followers = 1``).

    Parameters
    ----------
    n_pairs
        Number of pairs; pair ``i`` uses child ``i`` of ``SeedSequence(seed)`` and is named
        ``f"{run_prefix}{i + 1:02d}"``.
    seed
        Base seed.
    run_prefix
        Prefix of the run labels.
    **kwargs
        Passed to :func:`synthetic_platoon` (not ``n_followers``, ``seed``, ``run``).

    Returns
    -------
    list of SyntheticRun
    """
    if int(n_pairs) < 1:
        raise input_error(_WHERE, "argument 'n_pairs'", repr(n_pairs), "an integer >= 1")
    for k in ("n_followers", "seed", "run"):
        if k in kwargs:
            raise input_error(_WHERE, f"argument '{k}'", "given", "not given (set per pair)")
    kids = np.random.SeedSequence(int(seed)).spawn(int(n_pairs))
    return [
        synthetic_platoon(n_followers=1, seed=kids[i], run=f"{run_prefix}{i + 1:02d}", **kwargs)
        for i in range(int(n_pairs))
    ]


def write_tidy_csv(trajectories: pd.DataFrame, path: str | Path) -> Path:
    """Write one run in the tidy CSV layout (``run,vehicle,time_s,position_m,speed_mps``).

    Parameters
    ----------
    trajectories
        A canonical table of a single run (:attr:`SyntheticRun.trajectories`).
    path
        Output file; its folder is created.

    Returns
    -------
    pathlib.Path
        The path written. Times with 6 decimals, positions and speeds with 6 (µm, µm/s):
        the same table always gives the same bytes.
    """
    cols = ["run", "vehicle", "time_s", "position_m", "speed_mps"]
    missing = [c for c in cols if c not in trajectories.columns]
    if missing:
        raise input_error(_WHERE, "argument 'trajectories'", f"missing {missing}", str(cols))
    runs = pd.unique(trajectories["run"])
    if len(runs) != 1:
        raise input_error(_WHERE, "column 'run'", f"{len(runs)} runs", "exactly one run per file")
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    trajectories[cols].to_csv(p, index=False, float_format="%.6f", lineterminator="\n")
    return p

"""The sqrt-n theorem (eq. 21-26): speed std of follower n behind a constant-speed leader."""

from __future__ import annotations

from typing import Any

import numpy as np

from ..errors import input_error
from ._shared import _WHERE
from .params import StochasticNewellParams


def speed_std_theory(n: Any, params: StochasticNewellParams) -> np.ndarray:
    """Speed std of follower ``n`` behind a constant-speed leader (theorem, eq. 23-26).

    Implements ``STD(v_n) = sqrt(n) (w/tau) sigma_eps = sqrt(n) w sigma~`` with ``sigma_eps =
    tau sigma~`` (eq. A11). **Paper inconsistency:** eq. 25 carries the factor ``w/tau`` of
    eq. 23, ``Var(v_n) = (w/tau)^2 n sigma_eps^2``, but prints ``= n sigma_eps^2`` and eq. 26
    ``STD = sqrt(n) sigma_eps``, which drops it (and is not even in m/s); the form with the
    factor is the one that follows from eq. 23 and that the simulations obey.

    Parameters
    ----------
    n
        Follower number(s) ``n >= 0`` (0 = the leader, std 0).
    params
        Model parameters (uses ``w`` and ``sigma~``).

    Returns
    -------
    numpy.ndarray
        ``sqrt(n) * w * sigma~`` in m/s, same shape as ``n``.
    """
    arr = np.asarray(n, dtype=float)
    if not np.isfinite(arr).all() or (arr < 0).any():
        raise input_error(
            f"{_WHERE}.speed_std_theory", "argument 'n'", repr(n), "finite follower numbers >= 0"
        )
    return np.sqrt(arr) * params.w_mps * params.sigma_tilde_s

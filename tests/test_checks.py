"""The one argument-checking module (wavetime.checks) and its users."""

from __future__ import annotations

import numpy as np
import pytest

from wavetime import checks
from wavetime.errors import WavetimeInputError

NAMES = ("time_s", "x_leader_m", "x_follower_m")


def test_check_pair_returns_contiguous_arrays_and_the_step():
    t = np.arange(10) * 0.1
    x = np.linspace(0.0, 9.0, 20)[::2]  # a strided view
    tt, a, b, dt = checks.check_pair(t, x, x - 5.0, names=NAMES, source="here")
    assert a.flags["C_CONTIGUOUS"] and b.flags["C_CONTIGUOUS"] and tt.dtype == float
    assert dt == pytest.approx(0.1)


@pytest.mark.parametrize(
    ("change", "match"),
    [
        (lambda t, x: (t, x[:-1], x), "here: arguments 'time_s', 'x_leader_m', 'x_follower_m'"),
        (
            lambda t, x: (t, np.where(np.arange(t.size) == 4, np.nan, x), x),
            "'x_leader_m', sample 4",
        ),
        (lambda t, x: (np.r_[t[:6], t[6:] + 0.05], x, x), "'time_s', sample 6"),
        (lambda t, x: (t[:2], x[:2], x[:2]), "at least 3 samples"),
        (lambda t, x: (t.reshape(2, 5), x, x), "a 1-D array"),
    ],
)
def test_check_pair_names_what_is_wrong(change, match):
    t = np.arange(10) * 0.1
    x = np.arange(10.0)
    with pytest.raises(WavetimeInputError, match=match):
        checks.check_pair(*change(t, x), names=NAMES, source="here", min_samples=3)


@pytest.mark.parametrize("bad", [-1, 1.0, True, "3", None])
def test_check_seed_and_count_refuse_what_is_not_an_integer_in_range(bad):
    with pytest.raises(WavetimeInputError, match="argument 'seed'"):
        checks.check_seed(bad, "here")
    with pytest.raises(WavetimeInputError, match="an integer >= 2"):
        checks.check_count("follower", 1 if bad is None else bad, "here", low=2)
    assert checks.check_seed(np.int64(7), "here") == 7 and checks.check_count("n", 3, "x") == 3


def test_the_checks_have_one_definition():
    # the copies this module replaced are gone from the modules that held them
    from wavetime.calibration import _shared as cal_shared
    from wavetime.model import rng
    from wavetime.ssa import _shared as ssa_shared

    assert not hasattr(rng, "_check_seed") and not hasattr(cal_shared, "_check_seed")
    assert not hasattr(cal_shared, "_check_count") and not hasattr(ssa_shared, "_as_series")

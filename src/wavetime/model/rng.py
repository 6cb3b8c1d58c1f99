"""The model's random numbers: xoshiro256++ streams and a Ziggurat in numba."""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from ..errors import input_error
from ._shared import _WHERE

# =========================================================================== RNG (numba)
_U64 = np.uint64
_S17 = _U64(17)
_S23 = _U64(23)
_S45 = _U64(45)
_S8 = _U64(8)
_S1 = _U64(1)
_S11 = _U64(11)
_M255 = _U64(255)
_M1 = _U64(1)
_M52 = _U64(0x000FFFFFFFFFFFFF)
_TWO_M53 = 1.0 / 9007199254740992.0

_ZIG_R = 3.6541528853610088
_ZIG_INV_R = 1.0 / _ZIG_R


def _ziggurat_tables() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """256-layer normal Ziggurat tables (Marsaglia & Tsang 2000 setup, 52-bit mantissa)."""
    m1 = 2.0**52
    dn = _ZIG_R
    tn = dn
    vn = 4.92867323399e-3
    ki = np.zeros(256, dtype=np.uint64)
    wi = np.zeros(256)
    fi = np.zeros(256)
    q = vn / math.exp(-0.5 * dn * dn)
    ki[0] = np.uint64((dn / q) * m1)
    ki[1] = 0
    wi[0] = q / m1
    wi[255] = dn / m1
    fi[0] = 1.0
    fi[255] = math.exp(-0.5 * dn * dn)
    for i in range(254, 0, -1):
        dn = math.sqrt(-2.0 * math.log(vn / dn + math.exp(-0.5 * dn * dn)))
        ki[i + 1] = np.uint64((dn / tn) * m1)
        tn = dn
        fi[i] = math.exp(-0.5 * dn * dn)
        wi[i] = dn / m1
    return ki, wi, fi


_KI, _WI, _FI = _ziggurat_tables()


@njit(cache=True)
def _rotl(x, k):
    return (x << k) | (x >> (_U64(64) - k))


@njit(cache=True)
def _next_u64(s0, s1, s2, s3):
    """One xoshiro256++ output and the advanced state."""
    r = _rotl(s0 + s3, _S23) + s0
    t = s1 << _S17
    s2 ^= s0
    s3 ^= s1
    s1 ^= s2
    s0 ^= s3
    s2 ^= t
    s3 = _rotl(s3, _S45)
    return r, s0, s1, s2, s3


@njit(cache=True)
def _fill_normals(state, out, ki, wi, fi):
    """Fill ``out`` with N(0,1) draws from the xoshiro256++ ``state`` (advanced in place).

    256-layer Ziggurat (Marsaglia & Tsang 2000, numpy's variant on 52-bit mantissas). The
    generator step is written out inline: factoring it into a tuple-returning helper made the
    loop 2-3x slower in numba.
    """
    s0 = state[0]
    s1 = state[1]
    s2 = state[2]
    s3 = state[3]
    for i in range(out.size):
        while True:
            r = _rotl(s0 + s3, _S23) + s0
            t = s1 << _S17
            s2 ^= s0
            s3 ^= s1
            s1 ^= s2
            s0 ^= s3
            s2 ^= t
            s3 = _rotl(s3, _S45)
            idx = r & _M255
            r = r >> _S8
            sign = r & _M1
            rabs = (r >> _S1) & _M52
            x = float(np.int64(rabs)) * wi[idx]
            if sign:
                x = -x
            if rabs < ki[idx]:
                out[i] = x
                break
            if idx == 0:
                # tail beyond r (Marsaglia 1964)
                while True:
                    r1 = _rotl(s0 + s3, _S23) + s0
                    t = s1 << _S17
                    s2 ^= s0
                    s3 ^= s1
                    s1 ^= s2
                    s0 ^= s3
                    s2 ^= t
                    s3 = _rotl(s3, _S45)
                    r2 = _rotl(s0 + s3, _S23) + s0
                    t = s1 << _S17
                    s2 ^= s0
                    s3 ^= s1
                    s1 ^= s2
                    s0 ^= s3
                    s2 ^= t
                    s3 = _rotl(s3, _S45)
                    xx = -_ZIG_INV_R * math.log1p(-float(np.int64(r1 >> _S11)) * _TWO_M53)
                    yy = -math.log1p(-float(np.int64(r2 >> _S11)) * _TWO_M53)
                    if yy + yy > xx * xx:
                        break
                x = _ZIG_R + xx
                if (rabs >> _S8) & _M1:
                    x = -x
                out[i] = x
                break
            r1 = _rotl(s0 + s3, _S23) + s0
            t = s1 << _S17
            s2 ^= s0
            s3 ^= s1
            s1 ^= s2
            s0 ^= s3
            s2 ^= t
            s3 = _rotl(s3, _S45)
            u = float(np.int64(r1 >> _S11)) * _TWO_M53
            if (fi[idx - _M1] - fi[idx]) * u + fi[idx] < math.exp(-0.5 * x * x):
                out[i] = x
                break
    state[0] = s0
    state[1] = s1
    state[2] = s2
    state[3] = s3


@njit(cache=True)
def _uniform(state):
    """One U[0,1) draw from the xoshiro256++ ``state`` (advanced in place)."""
    r, s0, s1, s2, s3 = _next_u64(state[0], state[1], state[2], state[3])
    state[0] = s0
    state[1] = s1
    state[2] = s2
    state[3] = s3
    return float(np.int64(r >> _S11)) * _TWO_M53


def _rng_states(seed: int, n: int) -> np.ndarray:
    """``n`` independent xoshiro256++ states (n, 4) drawn from ``default_rng(seed)``."""
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise input_error(_WHERE, "argument 'seed'", repr(seed), "an integer >= 0")
    rng = np.random.default_rng(int(seed))
    st = rng.integers(0, np.iinfo(np.uint64).max, size=(n, 4), dtype=np.uint64, endpoint=True)
    st[:, 0] |= np.uint64(1)  # never the all-zero state
    return st


def standard_normals(seed: int, shape: tuple[int, ...]) -> np.ndarray:
    """Standard normals from the model's generator (Ziggurat on xoshiro256++), one stream per row.

    Useful as ``common_normals``/``normals`` (common random numbers) for the calibrations: the
    first axis indexes streams (runs), each filled sequentially, so ``standard_normals(s, (R, K))``
    row ``r`` is the same whatever ``R``.

    Parameters
    ----------
    seed
        Seed of ``numpy.random.default_rng`` that seeds the streams.
    shape
        Output shape; ``shape[0]`` streams of ``prod(shape[1:])`` draws each.

    Returns
    -------
    numpy.ndarray
        float64 array of ``shape``.
    """
    shape = tuple(int(s) for s in shape)
    if len(shape) < 1 or any(s < 0 for s in shape):
        raise input_error(
            _WHERE, "argument 'shape'", repr(shape), "a non-empty tuple of sizes >= 0"
        )
    st = _rng_states(seed, max(shape[0], 1))
    out = np.empty((shape[0], int(np.prod(shape[1:], dtype=np.int64))))
    _fill_rows(st, out, _KI, _WI, _FI)
    return out.reshape(shape)


@njit(cache=True, parallel=True)
def _fill_rows(states, out, ki, wi, fi):
    for r in prange(out.shape[0]):
        _fill_normals(states[r], out[r], ki, wi, fi)

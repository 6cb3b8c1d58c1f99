"""The model's random numbers: one numpy ``Generator`` stream per row (``SeedSequence.spawn``).

Every draw of the package's model simulations comes from here, before the numba kernels
run (which then only read arrays): :func:`standard_normals` for the noise of eq. 19 and
:func:`_bottleneck_draws` for the bottleneck. A hand-written xoshiro256++/Ziggurat generator
inside numba used to draw them in the kernels; ``benchmarks/bench_model.py`` measured no
gain from it, so the standard numpy streams replaced it (25-car platoon, 600 s, 200 runs, 1
thread: 1.26e8 vehicle-steps/s seeded, normals included, 1.43e8 on pre-drawn normals, vs.
about 1.25e8 with the in-kernel generator; ``standard_normals`` costs ~12 ns per normal).
"""

from __future__ import annotations

import numpy as np

from ..checks import check_seed
from ..errors import input_error
from ._shared import _WHERE


def standard_normals(seed: int, shape: tuple[int, ...]) -> np.ndarray:
    """Standard normals, one independent numpy stream per row (common random numbers).

    Row ``r`` is drawn by ``numpy.random.default_rng(SeedSequence(seed).spawn(R)[r])``
    (``Generator.standard_normal``, filled in C order), so rows are independent streams, the
    array is a deterministic function of ``seed``, and row ``r`` of ``standard_normals(s, (R,
    K))`` is the same whatever ``R`` (the ``r``-th child of a ``SeedSequence`` does not depend
    on how many are spawned). Used as ``common_normals``/``normals`` by the calibrations and
    by :func:`~wavetime.model.simulate_platoon` for its seeded runs.

    Parameters
    ----------
    seed
        Integer ``>= 0`` seeding the ``numpy.random.SeedSequence``.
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
    seed = check_seed(seed, _WHERE)
    out = np.empty((shape[0], int(np.prod(shape[1:], dtype=np.int64))))
    for row, child in zip(out, np.random.SeedSequence(seed).spawn(shape[0]), strict=True):
        np.random.default_rng(child).standard_normal(out=row)
    return out.reshape(shape)


def _bottleneck_draws(
    seed: int, n_steps: int, n_slots: int, n_ids: int
) -> tuple[np.ndarray, np.ndarray]:
    """The bottleneck's random numbers: ``(n_steps, n_slots)`` normals and ``(n_ids,)`` uniforms.

    Two independent streams (``SeedSequence(seed).spawn(2)``): normal ``[k, s]`` drives eq. 19
    at step ``k`` for the vehicle in ring slot ``s`` (at most one vehicle per slot and step),
    uniform ``[i]`` is vehicle ``i``'s rubbernecking draw (used once, on entering the zone).
    """
    noise, rub = np.random.SeedSequence(check_seed(seed, _WHERE)).spawn(2)
    z = np.random.default_rng(noise).standard_normal((n_steps, n_slots))
    u = np.random.default_rng(rub).random(n_ids)
    return z, u

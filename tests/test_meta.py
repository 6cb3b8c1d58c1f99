"""Deterministic, atomic writers and provenance metadata."""

from __future__ import annotations

import hashlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
import pytest

from wavetime.meta import (
    atomic_path,
    config_hash,
    derive_seed,
    read_metadata,
    save_png,
    write_parquet,
)


def _sha(p):
    return hashlib.sha256(p.read_bytes()).hexdigest()


def test_parquet_same_input_same_bytes_and_metadata(tmp_path):
    df = pd.DataFrame({"time_s": np.arange(5) * 0.1, "speed_mps": np.linspace(0, 1, 5)})
    write_parquet(df, tmp_path / "a.parquet", params={"b": 2, "a": [1, 2]})
    write_parquet(df, tmp_path / "b.parquet", params={"a": [1, 2], "b": 2})
    assert _sha(tmp_path / "a.parquet") == _sha(tmp_path / "b.parquet")
    meta = read_metadata(tmp_path / "a.parquet")
    assert meta["config_hash"] == config_hash({"a": [1, 2], "b": 2})
    write_parquet(df, tmp_path / "c.parquet", params={"a": [1, 3], "b": 2})
    assert read_metadata(tmp_path / "c.parquet")["config_hash"] != meta["config_hash"]


def test_png_same_figure_same_bytes(tmp_path):
    for name in ["a.png", "b.png"]:
        fig, ax = plt.subplots()
        ax.plot([0, 1], [1, 0])
        ax.set_xlabel("time (s)")
        save_png(fig, tmp_path / name)
    assert _sha(tmp_path / "a.png") == _sha(tmp_path / "b.png")


def test_atomic_write_leaves_nothing_on_failure(tmp_path):
    target = tmp_path / "out.parquet"
    with pytest.raises(RuntimeError), atomic_path(target) as tmp:
        tmp.write_text("half")
        raise RuntimeError("killed")
    assert not target.exists()
    assert list(tmp_path.iterdir()) == []


def test_derive_seed_stable_and_distinct():
    assert derive_seed(1, "hefei", "r1", 2) == derive_seed(1, "hefei", "r1", 2)
    assert derive_seed(1, "hefei", "r1", 2) != derive_seed(1, "hefei", "r1", 3)
    assert derive_seed(1, "x") != derive_seed(2, "x")
    assert 0 <= derive_seed(123, "a") < 2**63
    # all 63 bits are used (a 60-bit seed would never reach 2**62 in 200 draws: p = 2**-400)
    seeds = [derive_seed(7, "run", k) for k in range(200)]
    assert max(seeds) >= 2**62 and len(set(seeds)) == 200
    # string keys that differ only by concatenation point name different jobs
    assert derive_seed(1, "ab", "c") != derive_seed(1, "a", "bc")


def test_constant_step_names_the_first_bad_sample():
    import numpy as np

    from wavetime.errors import WavetimeInputError
    from wavetime.grid import constant_step, snap

    t = np.arange(50) * 0.1
    assert constant_step(t, source="x") == pytest.approx(0.1)
    assert constant_step(t, source="x", dt_s=0.1) == 0.1
    bad = t.copy()
    bad[20:] += 0.05
    with pytest.raises(WavetimeInputError, match=r"x: argument 'time_s', sample 20 \(t = 2.05 s\)"):
        constant_step(bad, source="x")
    back = t.copy()
    back[7] = back[6]
    with pytest.raises(WavetimeInputError, match="sample 7: found t = 0.6.* strictly increasing"):
        constant_step(back, source="x", rtol=np.inf)
    with pytest.raises(WavetimeInputError, match="constant step dt_s = 0.2 s"):
        constant_step(t, source="x", dt_s=0.2)
    # the snap rule: 0.7 / 0.1 is 7 up to rounding, 7.1 is not
    assert snap(0.7 / 0.1) == 7.0 and snap(7.1) == 7.1

"""Tile coder: the thesis's feature counts, tiles3's documented example, determinism, range, clamping."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from acrl_lfd.learning.presets import load_preset
from acrl_lfd.learning.tiles import History, HistoryCoder, TileCoder, hash_indices, tiles3_coordinates


def _coder(name: str) -> TileCoder:
    return TileCoder.from_config(load_preset(name)["tiles"])


def test_study1_counts():
    c = _coder("study1")
    assert c.num_features == 25 * 4**4 + 25 * 8**4 + 1 == 108_801
    assert c.num_active == 51
    assert c.memory_size == 2048
    assert c.size == 2049
    assert c.active(np.full(4, 0.3)).shape == (51,)


def test_study2_counts():
    c = _coder("study2")
    assert c.num_features == 5 * 64 * (10 * 4 * 8 * 12) + 1 == 1_228_801
    assert c.num_active == 321
    assert c.size == c.num_features
    assert c.active(np.full((5, 4), 0.3)).shape == (321,)


def test_gvf_counts():
    c = _coder("gvf")
    assert c.num_active == 33
    assert c.size == 8193


def test_every_unhashed_tile_is_reachable_and_unique():
    c = TileCoder(2, [(3, (2, 3)), (2, 4)], bias=True)
    assert c.num_features == 3 * 6 + 2 * 16 + 1
    g = np.linspace(0.0, 1.0, 301)
    seen = set()
    for a in g:
        for b in g[::7]:
            ids = c.tile_ids([a, b])
            assert len(set(ids.tolist())) == ids.size
            seen.update(ids.tolist())
    assert seen == set(range(c.num_tiles))


def test_exactly_r_tiles_per_dimension_per_tiling():
    c = TileCoder(1, [(25, 4)], bias=False)
    coords = np.array([c.coordinates([x])[0, :, 0] for x in np.linspace(0, 1, 2001)])
    assert coords.min() == 0 and coords.max() == 3
    for t in range(25):
        assert set(coords[:, t].tolist()) == {0, 1, 2, 3}


def _iht_numbering(rows_per_point):
    table, out = {}, []
    for rows in rows_per_point:
        out.append([table.setdefault(tuple(r), len(table)) for r in rows.tolist()])
    return out


def test_tiles3_manual_example():
    points = [[3.6, 7.21], [3.7, 7.21], [4, 7], [37.2, 7]]
    got = _iht_numbering([tiles3_coordinates(8, p) for p in points])
    assert got == [
        [0, 1, 2, 3, 4, 5, 6, 7],
        [0, 1, 2, 8, 4, 5, 6, 7],
        [9, 10, 11, 8, 4, 12, 6, 7],
        [13, 14, 15, 16, 17, 18, 19, 20],
    ]


def test_asymmetric_option_partitions_like_tiles3():
    """Two inputs share a tile of tiling t in the coder iff they do in tiles3 (same tile width)."""
    n, r = 8, 6
    c = TileCoder(2, [(n, r)], offsets="asymmetric", bias=False)
    unit = (r * n - n + 1) / n  # tiles3 takes inputs in tile units
    rng = np.random.default_rng(3)
    pts = rng.random((400, 2)) * 0.999
    ours = np.array([c.coordinates(p)[0] for p in pts])
    ref = np.array([tiles3_coordinates(n, p * unit)[:, 1:] for p in pts])
    for i in range(0, 400, 2):
        same_ours = (ours[i] == ours[i + 1]).all(axis=1)
        same_ref = (ref[i] == ref[i + 1]).all(axis=1)
        np.testing.assert_array_equal(same_ours, same_ref)
    # with 8 tilings and 2 signals, the asymmetric displacement is (t, 3t mod 8): not the uniform one
    u = TileCoder(2, [(n, r)], offsets="uniform", bias=False)
    assert not np.array_equal(u._disp, c._disp)


def test_indices_in_range_and_bias_last():
    for name in ("study1", "study2", "gvf"):
        c = _coder(name)
        rng = np.random.default_rng(0)
        shape = (c.history, c.num_signals) if c.history > 1 else (c.num_signals,)
        for _ in range(200):
            ids = c.active(rng.uniform(-0.5, 1.5, size=shape))
            assert ids.dtype.kind == "i"
            assert ids.min() >= 0 and ids.max() < c.size
            assert ids[-1] == c.bias_index == c.size - 1
            assert (ids[:-1] != c.bias_index).all()


def test_out_of_range_inputs_are_clamped():
    c = _coder("study1")
    np.testing.assert_array_equal(c.active([-3.0, 0.2, 1.7, 0.5]), c.active([0.0, 0.2, 1.0, 0.5]))
    np.testing.assert_array_equal(c.active([1e9, -1e9, 1.0, 0.0]), c.active([1.0, 0.0, 1.0, 0.0]))


def test_bad_input_gives_clear_errors():
    c = _coder("study1")
    with pytest.raises(ValueError, match="non-finite"):
        c.active([0.1, float("nan"), 0.2, 0.3])
    with pytest.raises(ValueError, match="signals"):
        c.active([0.1, 0.2])
    with pytest.raises(ValueError, match="offsets"):
        TileCoder(2, [(4, 4)], offsets="random")
    with pytest.raises(ValueError, match="unknown"):
        TileCoder.from_config({"num_signals": 2, "levels": [], "tilings": 3})


def test_levels_and_lags_do_not_share_tiles():
    c = TileCoder(2, [(4, 4), (4, 4)], history=2, bias=False)
    ids = c.tile_ids(np.array([[0.3, 0.3], [0.3, 0.3]]))
    assert len(set(ids.tolist())) == ids.size == 16


def test_history_window_newest_first():
    h = History(3, 2)
    np.testing.assert_array_equal(h.push([0.1, 0.2]), [[0.1, 0.2]] * 3)
    h.push([0.3, 0.4])
    w = h.push([0.5, 0.6])
    np.testing.assert_array_equal(w, [[0.5, 0.6], [0.3, 0.4], [0.1, 0.2]])
    h.reset()
    np.testing.assert_array_equal(h.push([0.9, 0.9]), [[0.9, 0.9]] * 3)
    inferred = History(2)
    np.testing.assert_array_equal(inferred.push([0.1, 0.2, 0.3]), [[0.1, 0.2, 0.3]] * 2)
    with pytest.raises(ValueError, match="3 signals"):
        inferred.push([0.1, 0.2])


def test_config_round_trip():
    c = _coder("study2")
    d = TileCoder.from_config(json.loads(json.dumps(c.config())))
    x = np.random.default_rng(1).random((5, 4))
    np.testing.assert_array_equal(c.active(x), d.active(x))


def test_hash_spreads_like_random():
    slots = hash_indices(np.arange(2624), 8192, 7)
    collided = 2624 - np.unique(slots).size
    assert collided < 2 * 379  # a random hash into 8192 slots collides about 379 of 2624 tiles
    assert not np.array_equal(slots, hash_indices(np.arange(2624), 8192, 8))


_CHILD = """
import json, sys
import numpy as np
from acrl_lfd.learning.presets import load_preset
from acrl_lfd.learning.tiles import TileCoder
c = TileCoder.from_config(load_preset("study1")["tiles"])
pts = np.linspace(0.0, 1.0, 40).reshape(10, 4)
print(json.dumps([c.active(p).tolist() for p in pts]))
"""


def test_indices_identical_across_processes():
    src = str(Path(__file__).resolve().parents[2] / "src")
    runs = []
    for seed in ("0", "12345"):
        env = dict(os.environ, PYTHONHASHSEED=seed)
        env["PYTHONPATH"] = src + os.pathsep + env.get("PYTHONPATH", "")
        out = subprocess.run(
            [sys.executable, "-c", _CHILD], env=env, check=True, capture_output=True, text=True, timeout=120
        )
        runs.append(json.loads(out.stdout))
    assert runs[0] == runs[1]
    c = _coder("study1")
    here = [c.active(p).tolist() for p in np.linspace(0.0, 1.0, 40).reshape(10, 4)]
    assert here == runs[0]


def test_indices_independent_of_visit_order():
    a, b = _coder("study1"), _coder("study1")
    pts = np.random.default_rng(5).random((50, 4))
    first = [a.active(p).tolist() for p in pts]
    second = [b.active(p).tolist() for p in pts[::-1]][::-1]
    assert first == second


def test_hash_values_are_fixed():
    """Stored policies rely on these exact indices: changing the hash is a format change."""
    assert hash_indices(np.array([0, 1, 2, 3, 108799]), 2048, 1).tolist() == [1524, 1127, 1602, 393, 532]


@pytest.mark.parametrize("batch", [None, 3])
def test_history_coder_equals_coding_the_window(batch):
    c = _coder("study2")
    stream = HistoryCoder(c, batch)
    windows = [History(c.history, c.num_signals) for _ in range(batch or 1)]
    rng = np.random.default_rng(9)
    for step in range(12):
        if step == 7:
            stream.reset()
            for h in windows:
                h.reset()
        obs = rng.uniform(-0.2, 1.2, size=(batch or 1, c.num_signals))
        got = stream.push(obs if batch else obs[0])
        want = np.stack([c.active(h.push(o)) for h, o in zip(windows, obs)])
        np.testing.assert_array_equal(got, want if batch else want[0])
    np.testing.assert_array_equal(c.active_batch(np.stack([h.window for h in windows])), np.atleast_2d(got))
    with pytest.raises(ValueError, match="shape"):
        stream.push(np.zeros(7))


def test_batch_coding_equals_one_at_a_time():
    c = _coder("study1")
    x = np.random.default_rng(2).random((3, 4))
    np.testing.assert_array_equal(c.active_batch(x), np.stack([c.active(r) for r in x]))


@pytest.mark.parametrize("offsets", ["uniform", "asymmetric"])
def test_coordinates_follow_the_integer_definition(offsets):
    """c = min((floor(x (R n - n + 1)) + d) // n, R - 1), also at inputs on tile boundaries."""
    n, res = 25, (4, 8, 3)
    c = TileCoder(3, [(n, res)], offsets=offsets, bias=False)
    r = np.array(res)
    units = r * n - n + 1
    rng = np.random.default_rng(4)
    boundaries = rng.integers(0, units + 1, size=(300, 3)) / units  # x (R n - n + 1) integral
    for x in np.vstack([boundaries, rng.random((300, 3)), [[0, 0, 0], [1, 1, 1]]]):
        q = np.floor(x * units).astype(np.int64)
        t = np.arange(n)[:, None]
        d = t if offsets == "uniform" else (t * (2 * np.arange(3) + 1)) % n
        want = np.minimum((q[None, :] + d) // n, r - 1)
        np.testing.assert_array_equal(c.coordinates(x)[0], want)


def test_hashed_indices_are_the_hash_of_the_tile_ids():
    c = _coder("study1")
    big = TileCoder(4, [(25, 4), (25, 8)], history=60, memory_size=2048, hash_seed=1)
    assert big._table is None  # too many tiles for a table: hashed on the fly
    rng = np.random.default_rng(8)
    for _ in range(20):
        x = rng.random(4)
        np.testing.assert_array_equal(c.active(x)[:-1], hash_indices(c.tile_ids(x), 2048, 1))
        window = rng.random((60, 4))
        np.testing.assert_array_equal(big.active(window)[:-1], hash_indices(big.tile_ids(window), 2048, 1))


@pytest.mark.parametrize("offsets", ["uniform", "asymmetric"])
def test_tabulated_ids_are_the_ravelled_coordinates(offsets):
    """The lookup tables that code a step give base + ravel(c) of the coordinates' definition."""
    c = TileCoder(3, [(5, (4, 8, 3)), (3, 6)], history=2, offsets=offsets, bias=False)
    rng = np.random.default_rng(5)
    per_tiling = np.array([4 * 8 * 3] * 5 + [6**3] * 3)
    base = np.concatenate([[0], np.cumsum(per_tiling)[:-1]])
    strides = np.array([[8 * 3, 3, 1]] * 5 + [[36, 6, 1]] * 3)
    edges = np.array([[0, 0, 0], [1, 1, 1], [-0.5, 1.5, 0.5]] * 2, dtype=float).reshape(3, 2, 3)
    for window in np.vstack([rng.random((50, 2, 3)), edges]):
        coords = c.coordinates(window)  # (lag, tiling, signal)
        want = (coords * strides).sum(axis=2) + base + (np.arange(2) * c.tiles_per_observation)[:, None]
        np.testing.assert_array_equal(c.tile_ids(window), want.reshape(-1))

#!/usr/bin/env python3
"""Cost of one full 3-joint learning step (tile coding + critic + actor) for the study 1 and study 2 presets.

Times, per update of all three learned joints:

* ``group``: the package's fast path, :class:`acrl_lfd.learning.acrl_group.ACRLGroup` (three learners in
  the same numpy calls) fed by batch tile coding (:class:`acrl_lfd.learning.tiles.HistoryCoder` for history
  presets);
* ``single``: three separate :class:`acrl_lfd.learning.acrl.ACRL` learners (the algorithm as written), each
  coded with ``TileCoder.active``;
* ``reference``: a straightforward implementation written here: pure-Python tile coding in the tiles3 style
  (loops over lags, tilings and signals; the same bounded grid and hash) and dense numpy traces and weights.

The three see the same drifting state stream (a bicep-curl-like rhythm at the 40 ms update period). The
reference also checks the fast path: it codes the same indices and, fed the same actions, ends with the same
policy means. Prints the median, 99th percentile and maximum step time, and the machine's load average, since
other work on the machine inflates the numbers.

Usage: bench_learning_step.py [--steps N] [--reference-steps N] [--preset study1|study2 ...]
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time
from pathlib import Path

import numpy as np

try:
    import acrl_lfd  # noqa: F401
except ImportError:  # run from a source checkout without the workspace sourced
    sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "src" / "acrl_lfd" / "src"))

from acrl_lfd.learning.acrl import ACRL
from acrl_lfd.learning.acrl_group import ACRLGroup
from acrl_lfd.learning.presets import load_preset
from acrl_lfd.learning.tiles import History, HistoryCoder, TileCoder

JOINTS = 3
UPDATE_PERIOD = 0.04  # s, the learning update period
MASK64 = (1 << 64) - 1


# -- the state stream --------------------------------------------------------------------------------------


def state_stream(steps: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """Normalized learner inputs (steps, joints, 4) = <emg, elbow angle, elbow velocity, joint angle>, and
    rewards (steps, joints): a 4 s curl rhythm with trial-to-trial tempo changes and sensor noise."""
    rng = np.random.default_rng(seed)
    tempo = 1.0 + 0.1 * np.cumsum(rng.normal(0.0, 0.01, steps))
    phase = 2.0 * math.pi * np.cumsum(tempo) * UPDATE_PERIOD / 4.0
    emg = 0.5 + 0.3 * np.cos(phase) + rng.normal(0.0, 0.02, steps)
    elbow = 0.5 + 0.35 * np.sin(phase)
    velocity = 0.5 + 0.35 * np.cos(phase)
    x = np.empty((steps, JOINTS, 4))
    targets = np.empty((steps, JOINTS))
    for j in range(JOINTS):
        targets[:, j] = 0.5 + 0.3 * np.sin(phase + 0.8 * j)
        angle = 0.5 + 0.3 * np.sin(phase + 0.8 * j - 0.3) + rng.normal(0.0, 0.005, steps)
        x[:, j] = np.stack([emg, elbow, velocity, angle], axis=1)
    return np.clip(x, 0.0, 1.0), -np.abs(targets - x[:, :, 3])


# -- the reference implementation --------------------------------------------------------------------------


def splitmix64(z: int, seed: int) -> int:
    z = (z + 0x9E3779B97F4A7C15 * ((seed + 1) & MASK64)) & MASK64
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & MASK64
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & MASK64
    return z ^ (z >> 31)


class ReferenceCoder:
    """Pure-Python tiles3-style coding: a loop per lag, tiling and signal."""

    def __init__(self, tiles: dict) -> None:
        self.d = tiles["num_signals"]
        self.history = tiles.get("history", 1)
        self.memory = tiles.get("memory_size")
        self.seed = tiles.get("hash_seed", 0)
        self.levels = []
        start = 0
        for level in tiles["levels"]:
            n, res = level["tilings"], level["resolution"]
            r = [res] * self.d if isinstance(res, int) else list(res)
            per_tiling = math.prod(r)
            self.levels.append((n, r, start, per_tiling))
            start += n * per_tiling
        self.per_observation = start
        slots = start * self.history if self.memory is None else self.memory
        self.bias = slots

    def active(self, window: list) -> list:
        ids = []
        for lag, obs in enumerate(window):
            for n, r, start, per_tiling in self.levels:
                q = [math.floor(min(max(v, 0.0), 1.0) * (ri * n - n + 1)) for v, ri in zip(obs, r)]
                for t in range(n):
                    index = 0
                    for qi, ri in zip(q, r):
                        index = index * ri + min((qi + t) // n, ri - 1)
                    tile = lag * self.per_observation + start + t * per_tiling + index
                    ids.append(splitmix64(tile, self.seed) % self.memory if self.memory else tile)
        ids.append(self.bias)
        return ids


class ReferenceACRL:
    """The same actor-critic with dense numpy traces and weights over every feature (in-place updates)."""

    def __init__(self, preset: dict, size: int, m: int) -> None:
        c = preset["acrl"]
        self.a_v, self.a_mu = c["alpha_v"] / m, c["alpha_mu"] / m
        self.a_sigma = c["alpha_sigma_over_alpha_mu"] * self.a_mu
        self.gamma, self.gl = c["gamma"], c["gamma"] * c["lambda"]
        self.log_sigma_c, self.sigma_min = math.log(c["sigma_c"]), c["sigma_min"]
        self.w, self.u_mu, self.u_sigma = np.zeros(size), np.zeros(size), np.zeros(size)
        self.e_v, self.e_mu, self.e_sigma = np.zeros(size), np.zeros(size), np.zeros(size)
        self.tmp = np.zeros(size)

    def policy(self, idx: np.ndarray) -> tuple[float, float]:
        mu = float(self.u_mu[idx].sum())
        return mu, max(math.exp(float(self.u_sigma[idx].sum()) + self.log_sigma_c), self.sigma_min)

    def update(self, idx: np.ndarray, action: float, reward: float, idx_next: np.ndarray) -> float:
        mu, sigma = self.policy(idx)
        delta = reward + self.gamma * float(self.w[idx_next].sum()) - float(self.w[idx].sum())
        for e, w, alpha, g in (
            (self.e_v, self.w, self.a_v, 1.0),
            (self.e_mu, self.u_mu, self.a_mu, action - mu),
            (self.e_sigma, self.u_sigma, self.a_sigma, (action - mu) ** 2 - sigma**2),
        ):
            e *= self.gl
            np.add.at(e, idx, g)  # a hash collision repeats an index: each occurrence counts
            np.multiply(e, alpha * delta, out=self.tmp)
            w += self.tmp
        return delta


# -- timing ------------------------------------------------------------------------------------------------


def summarize(times: list) -> str:
    """Wall-clock median, mean, p99 and max, and the thread's CPU time (less sensitive to load)."""
    a = np.asarray(times) * 1e6
    wall, cpu = a[:, 0], a[:, 1]
    return (
        f"median {np.median(wall):7.1f}  mean {wall.mean():7.1f}  p99 {np.percentile(wall, 99):8.1f}"
        f"  max {wall.max():8.1f} us  (CPU median {np.median(cpu):7.1f}, mean {cpu.mean():7.1f} us)"
    )


def medians(times: list) -> np.ndarray:
    return np.median(np.asarray(times), axis=0)


def bench_group(preset: dict, x: np.ndarray, rewards: np.ndarray, warmup: int) -> tuple[list, ACRLGroup]:
    coder = TileCoder.from_config(preset["tiles"])
    learners = ACRLGroup.for_coder(preset["acrl"], coder, JOINTS, seed=1)
    stream = HistoryCoder(coder, batch=JOINTS) if coder.history > 1 else None
    code = stream.push if stream is not None else coder.active_batch
    learners.start(code(x[0]))
    learners.act()
    times = []
    clock, cpu = time.perf_counter, time.thread_time
    for k in range(1, x.shape[0]):
        began, began_cpu = clock(), cpu()
        features = code(x[k])
        learners.update(rewards[k], features)
        learners.act()
        times.append((clock() - began, cpu() - began_cpu))
    return times[warmup:], learners


def bench_single(preset: dict, x: np.ndarray, rewards: np.ndarray, warmup: int) -> list:
    coder = TileCoder.from_config(preset["tiles"])
    learners = [ACRL.for_coder(preset["acrl"], coder, seed=j) for j in range(JOINTS)]
    windows = [History(coder.history, coder.num_signals) for _ in range(JOINTS)]
    for j in range(JOINTS):
        learners[j].start(coder.active(windows[j].push(x[0, j])))
        learners[j].act()
    times = []
    clock, cpu = time.perf_counter, time.thread_time
    for k in range(1, x.shape[0]):
        began, began_cpu = clock(), cpu()
        for j in range(JOINTS):
            learners[j].update(float(rewards[k, j]), coder.active(windows[j].push(x[k, j])))
            learners[j].act()
        times.append((clock() - began, cpu() - began_cpu))
    return times[warmup:]


def bench_reference(
    preset: dict, x: np.ndarray, rewards: np.ndarray, warmup: int
) -> tuple[list, float, bool]:
    """Times the reference; also feeds the fast learners the reference's actions and features and compares."""
    coder = ReferenceCoder(preset["tiles"])
    fast_coder = TileCoder.from_config(preset["tiles"])
    size, m = fast_coder.size, fast_coder.num_active
    refs = [ReferenceACRL(preset, size, m) for _ in range(JOINTS)]
    fast = ACRLGroup.for_coder(preset["acrl"], fast_coder, JOINTS)
    k_hist = coder.history
    windows = [[list(x[0, j])] * k_hist for j in range(JOINTS)]
    idx = [np.array(coder.active(windows[j])) for j in range(JOINTS)]
    fast.start(np.stack(idx))
    rng = np.random.default_rng(2)
    same_features = True
    times = []
    clock, cpu = time.perf_counter, time.thread_time
    for k in range(1, x.shape[0]):
        actions = []
        for j in range(JOINTS):
            mu, sigma = refs[j].policy(idx[j])
            actions.append(mu + sigma * float(rng.standard_normal()))
        began, began_cpu = clock(), cpu()
        nxt = []
        for j in range(JOINTS):
            windows[j] = [list(x[k, j]), *windows[j][:-1]]
            nxt.append(np.array(coder.active(windows[j])))
            refs[j].update(idx[j], actions[j], float(rewards[k, j]), nxt[j])
        times.append((clock() - began, cpu() - began_cpu))
        fast_x = np.stack(
            [fast_coder.active(np.array(windows[j]) if k_hist > 1 else windows[j][0]) for j in range(JOINTS)]
        )
        same_features &= bool(np.array_equal(fast_x, np.stack(nxt)))
        fast.hold(actions)
        fast.update(rewards[k], fast_x)
        idx = nxt
    mu_ref = np.array([refs[j].policy(idx[j])[0] for j in range(JOINTS)])
    return times[warmup:], float(np.abs(fast.mu - mu_ref).max()), same_features


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=3000, help="timed steps of the fast paths")
    parser.add_argument("--reference-steps", type=int, default=150, help="timed steps of the reference")
    parser.add_argument("--warmup", type=int, default=300, help="untimed steps first (traces fill up)")
    parser.add_argument("--preset", action="append", choices=["study1", "study2"], help="default: both")
    args = parser.parse_args()
    presets = args.preset or ["study1", "study2"]

    print(
        f"one learning step of {JOINTS} joints (tile coding + critic + actor), update period "
        f"{UPDATE_PERIOD * 1e3:.0f} ms"
    )
    print(
        f"python {sys.version.split()[0]}, numpy {np.__version__}, {os.cpu_count()} CPUs, "
        f"load average before: {' '.join(f'{v:.2f}' for v in os.getloadavg())}"
    )
    for name in presets:
        preset = load_preset(name)
        coder = TileCoder.from_config(preset["tiles"])
        x, rewards = state_stream(args.warmup + args.steps + 1)
        print(
            f"\n{name}: {coder.num_features:,} features -> {coder.size:,} weights per learner, m = "
            f"{coder.num_active}"
        )
        group_times, group = bench_group(preset, x, rewards, args.warmup)
        print(f"  group     {summarize(group_times)}   ({group.num_traced} traced features, 3 joints)")
        single_times = bench_single(preset, x, rewards, args.warmup)
        print(f"  single    {summarize(single_times)}")
        xr, rr = state_stream(args.reference_steps + 21)
        ref_times, mu_diff, same = bench_reference(preset, xr, rr, 20)
        print(f"  reference {summarize(ref_times)}")
        speedup = medians(ref_times) / medians(group_times)
        print(f"  speed-up of group over reference (medians): {speedup[0]:.0f}x wall, {speedup[1]:.0f}x CPU")
        per_step = float(np.mean(np.asarray(group_times)[:, 0]))
        print(
            f"  learning-step throughput (mean step): {UPDATE_PERIOD / per_step / 60.0:.1f} simulated minutes"
            f" per wall second ({45 * 60 / UPDATE_PERIOD * per_step:.1f} s of steps for 45 simulated minutes)"
        )
        print(f"  check against the reference: same features {same}, max |mu difference| {mu_diff:.2e}")
    print(f"\nload average after: {' '.join(f'{v:.2f}' for v in os.getloadavg())}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

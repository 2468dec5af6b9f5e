"""Env speed: steps per second of :class:`beclone.env.vector.VecEnv` with random masked actions.

Every step builds every row's observation and flat mask, samples a uniformly
random action allowed by each row's mask (:func:`beclone.env.vector.sample_masked`),
decodes and issues it, runs the bot if any, cycles the games and computes the
rewards. Configurations, for each representation:

==============  ==============================  ==========================  ================
 name            map                             games                       rows per step
==============  ==============================  ==========================  ================
 selfplay-4      16x16/basesWorkers16x16         4 self-play games           8
 selfplay-8      16x16/basesWorkers16x16         8 self-play games           16
 bots-8          8x8/basesWorkers8x8             8 games vs WorkerRush       8
==============  ==============================  ==========================  ================

gym-microrts 0.6.0 counts a row as one "env" (``num_selfplay_envs=8`` is 4
games, 8 rows), so ``rows/s`` compares with its figures: about 14.8k env
steps/s for 8 self-play envs on 16x16 and 4k vs scripted bots on 8x8 on a
2-core machine. ``cycles/s`` counts game cycles. ``env %`` is the share of
the time spent in ``VecEnv.step`` (the rest is the sampling of actions).

Usage::

    python3 benchmarks/env.py [--steps 2000] [--seed 0] [--only selfplay-4 ...] [--repeat 1] [--profile]

``rows/cpu-s`` divides by the process's CPU time, the steadier figure on a
shared machine; ``--repeat N`` runs each configuration N times and keeps the
run with the best CPU-time figure. ``--profile`` prints the top functions by
own time for each configuration;
``--supersuit`` adds ``supersuit-4``: the same 4 self-play games on 16x16
through SuperSuit's ``pettingzoo_env_to_vec_env_v1`` + ``concat_vec_envs_v1``
over the PettingZoo env (masks as tuples of per-component arrays).
"""

from __future__ import annotations

import argparse
import cProfile
import io
import pstats
import sys
import time
from pathlib import Path

if __package__ in (None, ""):
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np

from beclone.env.vector import VecEnv, sample_masked

CONFIGS = {
    "selfplay-4": ("16x16/basesWorkers16x16.xml", 4, None),
    "selfplay-8": ("16x16/basesWorkers16x16.xml", 8, None),
    "bots-8": ("8x8/basesWorkers8x8.xml", 8, "WorkerRush"),
}
GYM_MICRORTS = {"selfplay-4": 14_800, "selfplay-8": 14_800, "bots-8": 4_000}


def run(name: str, rep: str, steps: int, seed: int, profile: bool) -> dict:
    map_name, games, opponent = CONFIGS[name]
    venv = VecEnv(map_name, num_envs=games, representation=rep, opponent=opponent, max_cycles=2000, seed=seed)
    rng = np.random.default_rng(seed)
    obs, masks = venv.reset(seed=seed)
    for _ in range(20):  # warm-up
        obs, masks, *_ = venv.step(sample_masked(rng, masks, venv.action_nvec))
    prof = cProfile.Profile() if profile else None
    env_time = 0.0
    episodes = 0
    t0 = time.perf_counter()
    c0 = time.process_time()
    if prof:
        prof.enable()
    for _ in range(steps):
        a = sample_masked(rng, masks, venv.action_nvec)
        s = time.perf_counter()
        obs, masks, rewards, dones, infos = venv.step(a)
        env_time += time.perf_counter() - s
        episodes += len(infos["episodes"])
    if prof:
        prof.disable()
    wall = time.perf_counter() - t0
    cpu = time.process_time() - c0
    venv.close()
    out = {
        "config": name,
        "repr": rep,
        "rows": venv.num_rows,
        "rows/s": venv.num_rows * steps / wall,
        "rows/cpu-s": venv.num_rows * steps / cpu,
        "cycles/s": games * steps / wall,
        "env %": 100.0 * env_time / wall,
        "episodes": episodes,
    }
    if prof:
        buf = io.StringIO()
        pstats.Stats(prof, stream=buf).sort_stats("tottime").print_stats(25)
        out["profile"] = buf.getvalue()
    return out


def run_supersuit(rep: str, steps: int, seed: int) -> dict:
    """4 self-play games on 16x16 through SuperSuit (``supersuit_vec_env``), for comparison."""
    from beclone.env.vector import supersuit_vec_env

    venv = supersuit_vec_env(4, map=CONFIGS["selfplay-4"][0], representation=rep, max_cycles=2000)
    nvec = venv.action_space.nvec
    rng = np.random.default_rng(seed)
    obs, _ = venv.reset(seed=seed)
    t0 = time.perf_counter()
    c0 = time.process_time()
    env_time = 0.0
    for _ in range(steps):
        masks = np.concatenate(obs["action_mask"], axis=1).astype(bool)
        a = sample_masked(rng, masks, nvec)
        s = time.perf_counter()
        obs, *_ = venv.step(a)
        env_time += time.perf_counter() - s
    wall = time.perf_counter() - t0
    cpu = time.process_time() - c0
    venv.close()
    rows = venv.num_envs
    return {
        "config": "supersuit-4",
        "repr": rep,
        "rows": rows,
        "rows/s": rows * steps / wall,
        "rows/cpu-s": rows * steps / cpu,
        "cycles/s": 4 * steps / wall,
        "env %": 100.0 * env_time / wall,
        "episodes": 0,
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--only", nargs="*", default=list(CONFIGS), choices=list(CONFIGS))
    ap.add_argument("--repr", nargs="*", default=["gridnet", "global"], choices=["gridnet", "global"])
    ap.add_argument("--repeat", type=int, default=1, help="runs per configuration; the best CPU-time run is shown")
    ap.add_argument("--profile", action="store_true")
    ap.add_argument("--supersuit", action="store_true", help="also time 4 self-play games through SuperSuit")
    args = ap.parse_args(argv)
    print(
        f"{'config':<11} {'repr':<8} {'rows':>4} {'rows/s':>9} {'rows/cpu-s':>10} {'cycles/s':>9} "
        f"{'env %':>6} {'episodes':>8} {'gym-microrts':>12} {'ratio':>6}"
    )
    for name in args.only:
        for rep in args.repr:
            runs = [run(name, rep, args.steps, args.seed, args.profile) for _ in range(max(1, args.repeat))]
            r = max(runs, key=lambda x: x["rows/cpu-s"])
            ref = GYM_MICRORTS[name]
            print(
                f"{r['config']:<11} {r['repr']:<8} {r['rows']:>4} {r['rows/s']:>9.0f} {r['rows/cpu-s']:>10.0f} "
                f"{r['cycles/s']:>9.0f} {r['env %']:>6.1f} {r['episodes']:>8} {ref:>12} {r['rows/s'] / ref:>6.2f}"
            )
            if "profile" in r:
                print(r["profile"])
    if args.supersuit:
        for rep in args.repr:
            r = run_supersuit(rep, max(1, args.steps // 4), args.seed)
            print(
                f"{r['config']:<11} {r['repr']:<8} {r['rows']:>4} {r['rows/s']:>9.0f} {r['rows/cpu-s']:>10.0f} "
                f"{r['cycles/s']:>9.0f} {r['env %']:>6.1f} {'':>8} {GYM_MICRORTS['selfplay-4']:>12} "
                f"{r['rows/s'] / GYM_MICRORTS['selfplay-4']:>6.2f}"
            )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

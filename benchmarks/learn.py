"""Throughput of the learning pipeline: env steps per second with learning included, and what that means.

    python3 benchmarks/learn.py [--steps 20000] [--maps 4x4,8x8] [--workers 2]

Prints, per map: the VecEnv alone (random masked actions), A2C training (rollout +
update, the paper's network) and the estimated wall time of the full Table 3
reproduction at the paper's budget (3 maps x 2 methods x 3 seeds x 2M steps,
spread over ``--workers`` processes), plus demonstration recording and BC speed.
Single-threaded torch, as the reproduction's workers run.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import torch

if __package__ in (None, ""):
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))


def env_only(map_name: str, steps: int, num_envs: int = 8) -> float:
    from beclone.engine.maps import map_path
    from beclone.env.vector import VecEnv

    venv = VecEnv(map=map_path(map_name), num_envs=num_envs)
    obs, masks = venv.reset(seed=0)
    rng = np.random.default_rng(0)
    nvec = venv.action_nvec
    splits = np.cumsum(nvec)[:-1]
    t0 = time.perf_counter()
    n = 0
    while n < steps:
        acts = np.zeros((venv.num_rows, len(nvec)), np.int64)
        for r in range(venv.num_rows):
            for i, m in enumerate(np.split(masks[r], splits)):
                acts[r, i] = rng.choice(np.flatnonzero(m))
        obs, masks, *_ = venv.step(acts)
        n += num_envs
    return n / (time.perf_counter() - t0)


def a2c_speed(map_name: str, steps: int, masking: bool, **kw) -> float:
    from beclone.learn.a2c import A2CConfig, A2CTrainer

    tr = A2CTrainer(A2CConfig(map=map_name, masking=masking, **kw))
    tr.train(400)
    t0 = time.perf_counter()
    start = tr.global_step
    tr.train(steps)
    return (tr.global_step - start) / (time.perf_counter() - t0)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=20000)
    ap.add_argument("--maps", default="4x4,8x8")
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args()
    torch.set_num_threads(1)
    print(f"{'map':6} {'workload':42} {'figure':>14}")
    for m in args.maps.split(","):
        print(f"{m:6} {'VecEnv, 8 envs, random masked actions':42} {env_only(m, args.steps):10.0f} st/s")
        for masking in (False, True):
            sps = a2c_speed(m, args.steps, masking)
            label = f"A2C 8 envs x 5 steps, MLP 256x256, mask {'on' if masking else 'off'}"
            print(f"{m:6} {label:42} {sps:10.0f} st/s")
            full = 18 * 2_000_000 / sps / args.workers / 3600
            print(f"{m:6} {'  -> Table 3 at 2M steps, ' + str(args.workers) + ' workers':42} {full:11.1f} h")
        sps = a2c_speed(m, args.steps, True, num_envs=16, hidden=(128, 128))
        print(f"{m:6} {'A2C 16 envs, MLP 128x128, mask on':42} {sps:10.0f} st/s")
    from beclone.learn.bc import BCConfig
    from beclone.learn.bc import run as bc_run
    from beclone.learn.demos import DemoConfig, record

    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        record(DemoConfig(out=f"{tmp}/d", games=20, keep_types=("move", "harvest", "return"), units="harvesters"))
        dt = time.perf_counter() - t0
        print(f"{'4x4':6} {'demos, WorkerRush+WorkerDefense vs Idle':42} {40 / dt:9.1f} games/s")
        t0 = time.perf_counter()
        s = bc_run(BCConfig(data=f"{tmp}/d", out=f"{tmp}/bc", epochs=10, patience=10))
        dt = time.perf_counter() - t0
        print(f"{'4x4':6} {'BC, ' + str(s['samples']) + ' samples':42} {10 / dt:9.1f} epochs/s")


if __name__ == "__main__":
    main()

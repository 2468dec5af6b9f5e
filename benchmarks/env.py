"""Env speed: agent rows stepped per second with random masked actions, beside gym-microrts 0.6.0 in the same run.

Every step reads every row's observation and mask, samples a uniformly random
action allowed by each row's mask (per component, as
:func:`beclone.env.sample_masked` draws), decodes and issues it, runs the bot
if any, cycles the games and computes the rewards. Workloads:

=============  ==========================================  ==========================  =====  =======================
 name           path                                        games                       rows   gym-microrts side
=============  ==========================================  ==========================  =====  =======================
 parallel-16    ``parallel_env(...).step``, 16x16           1 self-play game            2      2 self-play envs
 parallel-8     the same on ``8x8/basesWorkers8x8``         1 self-play game            2      2 self-play envs, 8x8
 supersuit-8    SuperSuit ``pettingzoo_env_to_vec_env_v1``  8 self-play games, 16x16    16     8 self-play envs
                + ``concat_vec_envs_v1`` over the env
 selfplay-4     ``VecEnv``, 16x16                           4 self-play games           8      8 self-play envs
 selfplay-8     ``VecEnv``, 16x16                           8 self-play games           16     16 self-play envs
 bots-8         ``VecEnv``, 8x8, vs WorkerRush              8 games                     8      8 envs vs workerRushAI
=============  ==========================================  ==========================  =====  =======================

16x16 is ``16x16/basesWorkers16x16.xml``. A row is one agent of one game (a
gym-microrts "env"), so ``rows/s`` is agent-steps per second; ``cycles/s``
counts game cycles; ``env %`` is the share of the time spent inside the env's
``step`` (the rest is the sampling of actions and, for ``parallel_env``, the
flattening of the per-agent dicts).

``--gym-microrts-python PATH`` runs ``benchmarks/gym_microrts_env.py`` under
that Python (one with gym-microrts 0.6.0 and Java; its docstring says how to
install it) for the GridNet rows, once with ``MicroRTSGridModeVecEnv`` and
once with ``MicroRTSGridModeSharedMemVecEnv``, and prints the faster one's
figures: ``gm rows/s`` (its own sampling included, the same sampler), ``gm
rows/cpu-s`` (per CPU-second of its process, the JVM's threads included) and
``gm env rows/s`` (the time inside its ``step`` and ``get_action_mask``
only). ``ratio`` divides our ``rows/s`` by ``gm rows/s``, both with the same
sampling (the measure: random masked actions, observations and masks read
every step); ``cpu`` divides the two ``rows/cpu-s``; ``strict`` divides our ``rows/s`` (sampling included) by
``gm env rows/s`` (sampling left out): the comparison least favourable to us.

Usage::

    python3 benchmarks/env.py [--steps 2000] [--seed 0] [--only parallel-16 ...] [--repr gridnet global]
                              [--repeat 1] [--profile] [--gym-microrts-python PATH] [--gm-env plain shared] [--gm-global]
                              [--mask-layout flat|tuple] [--vec-workers N [M ...]] [--ss-cpus N [M ...]]

``rows/cpu-s`` divides by the process's CPU time, the steadier figure on a
shared machine; ``--repeat N`` plays N rounds per workload, each round one
gym-microrts run (per ``--gm-env`` kind) then ours, and each side's fastest
run (``rows/s``) is shown, beside the load averages when the row is printed.
``--profile`` prints the top functions
by own time for each of our workloads.

``--ss-cpus N [M ...]`` runs the ``supersuit-8`` workload with each of these
SuperSuit ``num_cpus`` in turn, in every round (default ``0``:
``concat_vec_envs_v1(num_cpus=0)`` in this process); a count above 1 goes
through :func:`beclone.env.supersuit_vec_env` (SuperSuit's ``ProcConcatVec``
with distinct seeds), shows as ``/cN`` after the config name, prints each
process's CPU milliseconds per step, and its ``rows/cpu-s`` divides by this
process's CPU time plus the workers'. Every SuperSuit row prints what
building and resetting its vector env cost.

``--gm-global`` also puts the gym-microrts columns beside the ``global``
rows. gym-microrts 0.6.0's vector envs have the GridNet layout only, so those
rows compare our ``global`` layout (one unit's action per step, a smaller
observation and mask) with its GridNet env: a looser comparison than the
GridNet rows', and one that favours us.

``--vec-workers N [M ...]`` runs the ``VecEnv`` workloads (selfplay-4,
selfplay-8, bots-8) through :func:`beclone.env.workers.make_vec_env` with
each of these worker counts in turn, in every round (default ``1``: one
``VecEnv`` in this process); a count other than 1 shows as ``/wN`` after the
config name, and its ``rows/cpu-s`` divides by this process's CPU time plus
the workers'.
"""

from __future__ import annotations

import argparse
import cProfile
import io
import json
import os
import pstats
import subprocess
import sys
import time
from pathlib import Path

if __package__ in (None, ""):
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np

import beclone.env as benv
from beclone.env.workers import make_vec_env

try:
    from beclone.env import sample_masked
except ImportError:  # an older layout of the package
    from beclone.env.vector import sample_masked

MAP16 = "16x16/basesWorkers16x16.xml"
MAP8 = "8x8/basesWorkers8x8.xml"
# name: (kind, map, games, opponent)
CONFIGS = {
    "parallel-16": ("parallel", MAP16, 1, None),
    "parallel-8": ("parallel", MAP8, 1, None),
    "supersuit-8": ("supersuit", MAP16, 8, None),
    "selfplay-4": ("vector", MAP16, 4, None),
    "selfplay-8": ("vector", MAP16, 8, None),
    "bots-8": ("vector", MAP8, 8, "WorkerRush"),
}
# name: gym-microrts driver arguments (its envs are agent rows)
GYM_MICRORTS = {
    "parallel-16": ["--map", "maps/" + MAP16, "--selfplay-envs", "2"],
    "parallel-8": ["--map", "maps/" + MAP8, "--selfplay-envs", "2"],
    "supersuit-8": ["--map", "maps/" + MAP16, "--selfplay-envs", "8"],
    "selfplay-4": ["--map", "maps/" + MAP16, "--selfplay-envs", "8"],
    "selfplay-8": ["--map", "maps/" + MAP16, "--selfplay-envs", "16"],
    "bots-8": ["--map", "maps/" + MAP8, "--selfplay-envs", "0", "--bot-envs", "8", "--bot", "workerRushAI"],
}
DRIVER = Path(__file__).resolve().parent / "gym_microrts_env.py"


def _flat(mask) -> np.ndarray:
    return np.concatenate(mask) if isinstance(mask, tuple) else mask


def _timed(step, sample, steps: int, profile: bool) -> tuple[float, float, float, int, str]:
    """Run ``steps`` of ``step(sample())``; (wall, cpu, time inside step, episodes, profile text)."""
    prof = cProfile.Profile(time.process_time) if profile else None  # CPU time: the machine may be shared
    env_time = 0.0
    episodes = 0
    t0 = time.perf_counter()
    c0 = time.process_time()
    if prof:
        prof.enable()
    for _ in range(steps):
        a = sample()
        s = time.perf_counter()
        episodes += step(a)
        env_time += time.perf_counter() - s
    if prof:
        prof.disable()
    wall = time.perf_counter() - t0
    cpu = time.process_time() - c0
    text = ""
    if prof:
        buf = io.StringIO()
        pstats.Stats(prof, stream=buf).sort_stats("tottime").print_stats(25)
        text = buf.getvalue()
    return wall, cpu, env_time, episodes, text


def run_vector(name: str, rep: str, steps: int, seed: int, profile: bool, workers: int = 1) -> dict:
    _, map_name, games, opponent = CONFIGS[name]
    venv = make_vec_env(
        map_name, num_envs=games, representation=rep, opponent=opponent, max_cycles=2000, seed=seed, workers=workers
    )
    rng = np.random.default_rng(seed)
    state = {}
    state["obs"], state["masks"] = venv.reset(seed=seed)
    for _ in range(20):  # warm-up
        state["obs"], state["masks"], *_ = venv.step(sample_masked(rng, state["masks"], venv.action_nvec))

    def sample():
        return sample_masked(rng, state["masks"], venv.action_nvec)

    def step(a):
        state["obs"], state["masks"], rewards, dones, infos = venv.step(a)
        return len(infos["episodes"])

    worker_cpu = getattr(venv, "worker_cpu_seconds", list)
    before = sum(worker_cpu())
    wall, cpu, env_time, episodes, text = _timed(step, sample, steps, profile)
    cpu += sum(worker_cpu()) - before  # the worker processes' CPU time too
    venv.close()
    label = name if workers == 1 else f"{name}/w{workers}"
    return _figures(label, rep, venv.num_rows, games, steps, wall, cpu, env_time, episodes, text)


def run_parallel(name: str, rep: str, steps: int, seed: int, profile: bool, layout: str | None) -> dict:
    """One self-play game through ``parallel_env(...).step``, as a PettingZoo user steps it."""
    _, map_name, games, _ = CONFIGS[name]
    kw = {} if layout is None else {"mask_layout": layout}
    env = benv.parallel_env(map=map_name, representation=rep, max_cycles=2000, **kw)
    nvec = env.action_space(env.possible_agents[0]).nvec
    rng = np.random.default_rng(seed)
    state = {"episodes": 0}
    state["obs"], _ = env.reset(seed=seed)

    agents = list(enumerate(env.possible_agents))
    masks = np.zeros((len(agents), int(np.sum(nvec))), dtype=np.int8)  # the agents' masks, stacked

    def sample():
        obs = state["obs"]
        for i, a in agents:
            masks[i] = _flat(obs[a]["action_mask"])
        acts = sample_masked(rng, masks, nvec)
        return {a: acts[i] for i, a in agents}

    def step(a):
        obs, rewards, terms, truncs, infos = env.step(a)
        for o in obs.values():
            o["observation"]  # noqa: B018 - read, as a learner reads it
        if not env.agents:
            obs, _ = env.reset()
            state["obs"] = obs
            return 1
        state["obs"] = obs
        return 0

    for _ in range(20):  # warm-up
        step(sample())
    wall, cpu, env_time, episodes, text = _timed(step, sample, steps, profile)
    env.close()
    return _figures(name, rep, len(env.possible_agents), games, steps, wall, cpu, env_time, episodes, text)


def _proc_cpu(pids: list[int]) -> float:
    """CPU seconds (user + system) the processes ``pids`` have used so far (0 where /proc cannot say)."""
    total = 0.0
    for pid in pids:
        try:
            fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        total += (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
    return total


def run_supersuit(name: str, rep: str, steps: int, seed: int, profile: bool, layout: str | None, cpus: int = 0) -> dict:
    """8 self-play games on 16x16 through SuperSuit's vector constructors, as the README's recipe builds them.

    ``cpus`` 0 or 1: ``pettingzoo_env_to_vec_env_v1`` then ``concat_vec_envs_v1(num_cpus=0)``; more:
    :func:`beclone.env.supersuit_vec_env` with ``num_cpus=cpus`` (SuperSuit's ``ProcConcatVec``, its
    seeds made distinct), the worker processes' CPU time counted in ``rows/cpu-s``.
    """
    import supersuit as ss

    _, map_name, games, _ = CONFIGS[name]
    kw = {} if layout is None else {"mask_layout": layout}
    started = time.perf_counter()
    if cpus > 1:
        venv = benv.supersuit_vec_env(games, num_cpus=cpus, map=map_name, representation=rep, max_cycles=2000, **kw)
    else:
        venv = ss.pettingzoo_env_to_vec_env_v1(
            benv.parallel_env(map=map_name, representation=rep, max_cycles=2000, **kw)
        )
        venv = ss.concat_vec_envs_v1(venv, games, num_cpus=0, base_class="gymnasium")
    nvec = venv.action_space.nvec
    rng = np.random.default_rng(seed)
    state = {}
    state["obs"], _ = venv.reset(seed=seed)
    label = name if cpus <= 1 else f"{name}/c{cpus}"
    print(f"# {label}: built and reset in {time.perf_counter() - started:.3f} s", flush=True)

    def sample():
        m = state["obs"]["action_mask"]
        masks = np.concatenate(m, axis=1) if isinstance(m, tuple) else m
        return sample_masked(rng, masks, nvec)

    def step(a):
        state["obs"], rewards, terms, truncs, infos = venv.step(a)
        return int(np.sum(terms | truncs))

    for _ in range(10):  # warm-up
        step(sample())
    workers = [p.pid for p in getattr(venv, "procs", [])]
    worker_cpu = [_proc_cpu([w]) for w in workers]
    wall, cpu, env_time, episodes, text = _timed(step, sample, steps, profile)
    if workers:
        used = [_proc_cpu([w]) - c for w, c in zip(workers, worker_cpu)]
        print(
            f"# {label}: CPU ms per step: main {1e3 * cpu / steps:.2f}, workers "
            + ", ".join(f"{1e3 * u / steps:.2f}" for u in used),
            flush=True,
        )
        cpu += sum(used)
    venv.close()
    return _figures(label, rep, venv.num_envs, games, steps, wall, cpu, env_time, episodes, text)


def _figures(name, rep, rows, games, steps, wall, cpu, env_time, episodes, text) -> dict:
    out = {
        "config": name,
        "repr": rep,
        "rows": rows,
        "rows/s": rows * steps / wall,
        "rows/cpu-s": rows * steps / cpu,
        "cycles/s": games * steps / wall,
        "env %": 100.0 * env_time / wall,
        "episodes": episodes,
    }
    if text:
        out["profile"] = text
    return out


def gym_microrts(
    python: str, name: str, steps: int, seed: int, kinds: tuple[str, ...] = ("plain", "shared")
) -> dict | None:
    """gym-microrts's figures for a workload: the faster of its GridNet vec envs ``kinds`` (None if all fail)."""
    best = None
    for kind in kinds:
        cmd = [python, str(DRIVER), "--env", kind, "--steps", str(steps), "--seed", str(seed), *GYM_MICRORTS[name]]
        env = dict(os.environ)
        env.pop("PYTHONPATH", None)
        p = subprocess.run(cmd, capture_output=True, text=True, env=env)
        lines = [ln for ln in p.stdout.splitlines() if ln.startswith("{")]
        if p.returncode != 0 or not lines:
            print(f"gym-microrts ({kind}) failed for {name}: {p.stderr.strip().splitlines()[-1:]}", file=sys.stderr)
            continue
        r = json.loads(lines[-1])
        if best is None or r["rows/s"] > best["rows/s"]:
            best = r
    return best


def _load() -> str:
    """The 1-, 5- and 15-minute load averages (the machine may be shared)."""
    if not hasattr(os, "getloadavg"):
        return "n/a"
    return "/".join(f"{x:.1f}" for x in os.getloadavg())


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--only", nargs="*", default=list(CONFIGS), choices=list(CONFIGS))
    ap.add_argument("--repr", nargs="*", default=["gridnet", "global"], choices=["gridnet", "global"])
    ap.add_argument("--repeat", type=int, default=1, help="rounds per workload (both sides); each side's best is shown")
    ap.add_argument(
        "--gm-env", nargs="*", default=["plain", "shared"], choices=["plain", "shared"], help="gym-microrts vec envs"
    )
    ap.add_argument("--profile", action="store_true")
    ap.add_argument("--mask-layout", choices=["flat", "tuple"], default=None, help="parallel_env's mask_layout")
    ap.add_argument(
        "--ss-cpus",
        nargs="+",
        type=int,
        default=[0],
        metavar="N",
        help="supersuit-8: SuperSuit's num_cpus, each in turn (0: concat_vec_envs_v1 in this process; N > 1: "
        "supersuit_vec_env's N worker processes)",
    )
    ap.add_argument("--gym-microrts-python", default="", help="a Python with gym-microrts 0.6.0, for its columns")
    ap.add_argument(
        "--gm-global",
        action="store_true",
        help="also compare the global rows with gym-microrts's GridNet env (its only vector env layout)",
    )
    ap.add_argument(
        "--vec-workers", nargs="+", type=int, default=[1], metavar="N", help="worker processes for the VecEnv rows"
    )
    args = ap.parse_args(argv)
    for name in args.only:
        games = CONFIGS[name][2]
        bad = [w for w in args.vec_workers if not 1 <= w <= games]
        if CONFIGS[name][0] == "vector" and bad:
            ap.error(f"--vec-workers: {bad[0]} for {name}, expected 1 to its {games} games")
        bad = [c for c in args.ss_cpus if not 0 <= c <= games]
        if CONFIGS[name][0] == "supersuit" and bad:
            ap.error(f"--ss-cpus: {bad[0]} for {name}, expected 0 to its {games} games")
    print(
        f"load average at start (1/5/15 min): {_load()} on {os.cpu_count()} cores; steps {args.steps}, seed {args.seed}"
    )
    print(
        f"{'config':<13} {'repr':<8} {'rows':>4} {'rows/s':>9} {'rows/cpu-s':>10} {'cycles/s':>9} {'env %':>6} "
        f"{'episodes':>8} {'gm rows/s':>10} {'gm rows/cpu-s':>13} {'gm env rows/s':>13} {'gm env':>23} {'ratio':>6} "
        f"{'cpu':>6} {'strict':>6} {'load 1/5/15':>14}"
    )
    for name in args.only:
        kind = CONFIGS[name][0]
        runs: dict[str, list[dict]] = {rep: [] for rep in args.repr}
        refs: list[dict] = []
        # the two sides alternate, each run once per round, so both meet the same machine load
        for _ in range(max(1, args.repeat)):
            if args.gym_microrts_python and ("gridnet" in args.repr or args.gm_global):
                ref = gym_microrts(args.gym_microrts_python, name, args.steps, args.seed, tuple(args.gm_env))
                if ref is not None:
                    refs.append(ref)
            for rep in args.repr:
                if kind == "vector":
                    for w in args.vec_workers:
                        key = rep if w == args.vec_workers[0] else f"{rep}/w{w}"
                        runs.setdefault(key, []).append(run_vector(name, rep, args.steps, args.seed, args.profile, w))
                elif kind == "parallel":
                    runs[rep].append(run_parallel(name, rep, args.steps, args.seed, args.profile, args.mask_layout))
                else:
                    steps = max(1, args.steps // 4)
                    for c in args.ss_cpus:
                        key = rep if c == args.ss_cpus[0] else f"{rep}/c{c}"
                        runs.setdefault(key, []).append(
                            run_supersuit(name, rep, steps, args.seed, args.profile, args.mask_layout, c)
                        )
        ref = max(refs, key=lambda x: x["rows/s"]) if refs else None
        for key in sorted(runs, key=lambda k: (args.repr.index(runs[k][0]["repr"]), k)):
            r = max(runs[key], key=lambda x: x["rows/s"])
            gm = ref if r["repr"] == "gridnet" or args.gm_global else None
            cols = ""
            ratio = ""
            if gm is not None:
                cols = f"{gm['rows/s']:>10.0f} {gm['rows/cpu-s']:>13.0f} {gm['env rows/s']:>13.0f} {gm['env']:>23}"
                ratio = (
                    f"{r['rows/s'] / gm['rows/s']:>6.2f} {r['rows/cpu-s'] / gm['rows/cpu-s']:>6.2f} "
                    f"{r['rows/s'] / gm['env rows/s']:>6.2f}"
                )
            print(
                f"{r['config']:<13} {r['repr']:<8} {r['rows']:>4} {r['rows/s']:>9.0f} {r['rows/cpu-s']:>10.0f} "
                f"{r['cycles/s']:>9.0f} {r['env %']:>6.1f} {r['episodes']:>8} {cols:>62} {ratio:>20} {_load():>14}",
                flush=True,
            )
            if "profile" in r:
                print(r["profile"])
    print(f"load average at end (1/5/15 min): {_load()}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

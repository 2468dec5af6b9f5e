"""Where the SuperSuit row's time goes: our env's ``step`` against SuperSuit's and gymnasium's own work, in CPU time.

Builds ``benchmarks/env.py``'s ``supersuit-8`` workload (8 self-play games on
16x16 GridNet through ``pettingzoo_env_to_vec_env_v1`` +
``concat_vec_envs_v1(num_cpus=0)``, random masked actions), times every copy's
``parallel_env.step`` inside SuperSuit's ``step`` and prints, per vector step
(16 agent rows), the CPU milliseconds of the sampling (``sample ms``), of
SuperSuit's ``step`` (``ss step ms``), of our env's ``step`` inside it
(``env step ms``) and of the rest (``rest ms``: SuperSuit's iteration and
stacking of actions and observations), the rows per CPU-second
(``rows/cpu-s``) and those the row would reach if our env's ``step`` took no
time at all (``rows/cpu-s*``). CPU time, because the machine may be shared.

Usage::

    python3 benchmarks/supersuit_overhead.py [--steps 600] [--seed 0] [--tree PATH ...]

``--tree`` runs the same measure on other checkouts of the project (each in
its own process, this tree's first), e.g. the code before a change.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

MAP16 = "16x16/basesWorkers16x16.xml"


def measure(steps: int, seed: int) -> dict:
    import numpy as np
    import supersuit as ss

    import beclone.env as benv
    from beclone.env.sampling import sample_masked

    env = benv.parallel_env(map=MAP16, representation="gridnet", max_cycles=2000)
    venv = ss.concat_vec_envs_v1(ss.pettingzoo_env_to_vec_env_v1(env), 8, num_cpus=0, base_class="gymnasium")
    inside = [0.0]
    for copy in venv.vec_envs:
        par = copy.par_env
        own_step = par.step

        def timed(actions, own_step=own_step):
            t = time.process_time()
            out = own_step(actions)
            inside[0] += time.process_time() - t
            return out

        par.step = timed
    obs, _ = venv.reset(seed=seed)
    rng = np.random.default_rng(seed)
    nvec = venv.action_space.nvec
    for _ in range(10):  # warm-up
        obs, *_ = venv.step(sample_masked(rng, obs["action_mask"], nvec))
    inside[0] = 0.0
    sampling = stepping = 0.0
    for _ in range(steps):
        t0 = time.process_time()
        a = sample_masked(rng, obs["action_mask"], nvec)
        t1 = time.process_time()
        obs, *_ = venv.step(a)
        t2 = time.process_time()
        sampling += t1 - t0
        stepping += t2 - t1
    rows = venv.num_envs
    venv.close()
    ms = 1e3 / steps
    rest = stepping - inside[0]
    return {
        "sample ms": sampling * ms,
        "ss step ms": stepping * ms,
        "env step ms": inside[0] * ms,
        "rest ms": rest * ms,
        "rows/cpu-s": rows * steps / (sampling + stepping),
        "rows/cpu-s*": rows * steps / (sampling + rest),
    }


COLUMNS = ["sample ms", "ss step ms", "env step ms", "rest ms", "rows/cpu-s", "rows/cpu-s*"]


def _json(steps: int, seed: int) -> str:
    return json.dumps(measure(steps, seed))


def _load() -> str:
    return "/".join(f"{x:.1f}" for x in os.getloadavg()) if hasattr(os, "getloadavg") else "n/a"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--steps", type=int, default=600)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--tree", nargs="*", default=[], help="other checkouts to measure the same way")
    args = ap.parse_args(argv)
    print(
        f"load average at start (1/5/15 min): {_load()} on {os.cpu_count()} cores; steps {args.steps}, seed {args.seed}"
    )
    print(f"{'tree':<32} " + " ".join(f"{c:>14}" for c in COLUMNS))
    here = Path(__file__).resolve()
    for tree in [str(here.parents[1]), *args.tree]:
        # the measuring code is this file's, the env the tree's
        code = (
            "import sys, runpy; sys.path.insert(0, sys.argv[1]); "
            "m = runpy.run_path(sys.argv[2]); print(m['_json'](int(sys.argv[3]), int(sys.argv[4])))"
        )
        env = dict(os.environ)
        env.pop("PYTHONPATH", None)
        cmd = [sys.executable, "-c", code, tree, str(here), str(args.steps), str(args.seed)]
        p = subprocess.run(cmd, capture_output=True, text=True, env=env)
        if p.returncode != 0:
            print(f"{tree}: failed: {p.stderr.strip().splitlines()[-1:]}", file=sys.stderr)
            continue
        r = json.loads(p.stdout.strip().splitlines()[-1])
        print(f"{tree:<32} " + " ".join(f"{r[c]:>14.0f}" if "rows" in c else f"{r[c]:>14.2f}" for c in COLUMNS))
    print(f"load average at end (1/5/15 min): {_load()}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

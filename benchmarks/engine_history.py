"""Engine speed across commits: benchmarks/engine.py's random legal play, ours only, commit beside commit.

Usage::

    python benchmarks/engine_history.py COMMIT [COMMIT ...] [--games 20] [--rounds 3] [--seed 0]
                                        [--maps 8x8/basesWorkers8x8.xml ...]
                                        [--bots MAP:BOT:BOT[:LIMIT] ...]

``--bots`` replaces the random legal play by bot games: for each pairing,
whole games through the match loop (``beclone.match.play_match``, unit-type
table 2, cancel-both, cycle limit ``LIMIT``, default 3000) between fresh
policies made by ``beclone.policy.make_policy`` (built-in names
from the tree's own ``agents.BUILTIN``), the games of round ``r``
seeded ``seed + r * games`` onward, as ``benchmarks/bots.py`` does; each
tree plays them with its own match loop, engine and bots (each game's bots
are fresh instances of the classes the names resolve to). Their outcome
digest chains the games' :attr:`MatchResult.digest` (every command of the
game), so ``same`` says whether the commits played the very same games.

Each commit's tree is exported with ``git archive`` into a temporary folder and
runs as it is: every measurement is a fresh process whose ``beclone`` and
``benchmarks`` packages come from that tree (checked before timing), calling
that commit's own ``benchmarks/engine.py`` ``play()`` with the given games,
map and seed (round ``r`` plays seed ``seed + r``, as ``engine.py`` does).
Rounds alternate the commits: in each round and map every commit plays once, in
an order rotated from round to round, so that all commits meet the same machine
load. ``play()`` times itself (CPU time of its process, after the map is
loaded), so process start and imports are not counted.

``--same-process`` instead loads every tree's ``beclone`` and ``benchmarks``
into this one process (each tree's modules imported afresh, the previous ones
put aside) and alternates their ``play()`` calls there: the finest A/B, as
both sides share the process, its memory and the machine's load moment by
moment. A ``--chunks N`` split plays each round's games as N alternating
parts of ``games / N`` games (the same games, in the same order).

Per commit and map: the median, lowest and highest cycles per CPU second over
the rounds, the median wall-clock figure, and the digest of the outcomes of all
its rounds. ``vs 1st`` is the median over the rounds of the commit's cycles
per CPU second divided by the first commit's in the same round (a paired
figure, steadier than the medians while the machine's load drifts). Equal
digests mean the commits played the same games; the last column says whether
a commit's digest equals the first commit's.
"""

from __future__ import annotations

import argparse
import hashlib
import importlib
import json
import os
import pkgutil
import random
import statistics
import subprocess
import sys
import tarfile
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
MAPS = ["8x8/basesWorkers8x8.xml", "16x16/basesWorkers16x16.xml"]

# Run in the exported tree (the current directory, first on sys.path): one play() of its benchmark.
WORKER = """
import json, sys
from pathlib import Path
tree = Path.cwd().resolve()
import beclone, benchmarks.engine as be
for mod in (beclone, be):
    if tree not in Path(mod.__file__).resolve().parents:
        sys.exit(f"{mod.__name__} came from {mod.__file__}, not from {tree}")
if sys.argv[1].startswith("bots:"):
    BOTS_PLAY
    print(json.dumps(bots_play(sys.argv[1], int(sys.argv[2]), int(sys.argv[3]))))
else:
    print(json.dumps(be.play(sys.argv[1], int(sys.argv[2]), int(sys.argv[3]))))
"""


def bots_play(workload: str, games: int, seed: int) -> dict:
    """``games`` bot games of the pairing ``bots:MAP:BOT:BOT:LIMIT`` with the modules imported now (see --bots)."""
    import hashlib
    import time

    from agents import BUILTIN
    from beclone.match import play_match
    from beclone.policy import make_policy

    _, map_name, a, b, limit = workload.split(":")
    # the tree's own bots, whatever is installed; imported and checked once before timing, then each game
    # gets fresh ones from their classes (resolving a module:Class spec reads every installed package's metadata)
    a, b = (type(make_policy(BUILTIN.get(x, x))) for x in (a, b))
    cycles, digests = 0, []
    c0, w0 = time.process_time(), time.perf_counter()
    for g in range(games):
        r = play_match(map_name, a(), b(), max_cycles=int(limit), seed=seed + g)
        cycles += r.cycles
        digests.append(r.digest)
    cpu, wall = time.process_time() - c0, time.perf_counter() - w0
    digest = hashlib.sha256(" ".join(digests).encode()).hexdigest()[:12]
    return {"games": games, "cycles": cycles, "cpu": cpu, "wall": wall, "digest": digest}


def bots_workload(spec: str) -> str:
    """``MAP:BOT:BOT[:LIMIT]`` as the workload name ``bots:MAP:BOT:BOT:LIMIT``; a clear error otherwise."""
    parts = spec.split(":")
    if len(parts) == 3:
        parts.append("3000")
    if len(parts) != 4 or not all(parts) or not parts[3].isdigit():
        raise SystemExit(f"engine_history: --bots {spec!r}: expected MAP:BOT:BOT or MAP:BOT:BOT:LIMIT")
    return "bots:" + ":".join(parts)


def _worker() -> str:
    import inspect
    import textwrap

    src = textwrap.indent(inspect.getsource(bots_play), "    ").strip()
    return WORKER.replace("BOTS_PLAY", src)


def export(commit: str, into: Path) -> tuple[str, Path]:
    """Export ``commit``'s tree under ``into``; its full hash and folder."""
    full = subprocess.run(
        ["git", "rev-parse", "--verify", f"{commit}^{{commit}}"], cwd=ROOT, capture_output=True, text=True
    )
    if full.returncode:
        raise SystemExit(f"engine_history: {commit}: not a commit of {ROOT} ({full.stderr.strip()})")
    sha = full.stdout.strip()
    folder = Path(tempfile.mkdtemp(prefix=f"eng-{sha[:7]}-", dir=into))
    archive = subprocess.run(
        ["git", "archive", sha, "beclone", "benchmarks", "maps", "agents"], cwd=ROOT, capture_output=True, check=True
    )
    with tempfile.TemporaryFile() as f:
        f.write(archive.stdout)
        f.seek(0)
        with tarfile.open(fileobj=f) as tar:
            tar.extractall(folder, filter="data")
    return sha, folder


def measure(folder: Path, map_name: str, games: int, seed: int) -> dict:
    """One ``play()`` of the tree in ``folder``, in a fresh process."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["PYTHONDONTWRITEBYTECODE"] = "1"
    p = subprocess.run(
        [sys.executable, "-c", _worker(), map_name, str(games), str(seed)],
        cwd=folder,
        env=env,
        capture_output=True,
        text=True,
    )
    if p.returncode:
        raise SystemExit(f"engine_history: {folder.name} on {map_name}: {p.stderr.strip()}")
    return json.loads(p.stdout)


def load_in_process(folder: Path) -> Callable[[str, int, int], dict]:
    """The ``play`` function of the tree in ``folder``, imported into this process beside the others.

    The tree's modules are kept apart and put into ``sys.modules`` for the
    time of each call (imports made inside functions find the same tree), the
    modules there before put back after it.
    """
    mine = ("beclone", "benchmarks", "agents")

    def ours() -> dict:
        return {k: m for k, m in sys.modules.items() if k.split(".")[0] in mine}

    before = ours()
    for k in before:
        del sys.modules[k]
    sys.path.insert(0, str(folder))
    try:
        import agents
        import beclone
        import beclone.engine.game  # noqa: F401  (imported inside functions elsewhere)
        import beclone.match
        import beclone.policy
        import benchmarks.engine as be

        for info in pkgutil.walk_packages(agents.__path__, "agents."):  # the bots, imported inside functions
            importlib.import_module(info.name)

        for mod in (beclone, be):
            if folder.resolve() not in Path(mod.__file__).resolve().parents:
                raise SystemExit(f"engine_history: {mod.__name__} came from {mod.__file__}, not from {folder}")
        modules = ours()
    finally:
        sys.path.remove(str(folder))
        for k in ours():
            del sys.modules[k]
        sys.modules.update(before)

    def play(map_name: str, games: int, seed: int) -> dict:
        before = ours()
        for k in before:
            del sys.modules[k]
        sys.modules.update(modules)
        try:
            if map_name.startswith("bots:"):
                return bots_play(map_name, games, seed)
            return be.play(map_name, games, seed)
        finally:
            for k in ours():
                del sys.modules[k]
            sys.modules.update(before)

    return play


def merge(parts: list[dict]) -> dict:
    """One result from the results of a round's parts (their digests chained)."""
    if len(parts) == 1:
        return parts[0]
    return {
        "games": sum(x["games"] for x in parts),
        "cycles": sum(x["cycles"] for x in parts),
        "cpu": sum(x["cpu"] for x in parts),
        "wall": sum(x["wall"] for x in parts),
        "digest": hashlib.sha256("".join(x["digest"] for x in parts).encode()).hexdigest()[:12],
    }


def uptime() -> str:
    try:
        return subprocess.run(["uptime"], capture_output=True, text=True).stdout.rstrip()
    except OSError:
        return " load average: " + ", ".join(f"{x:.2f}" for x in os.getloadavg())


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("commits", nargs="+", help="commits to compare (any git revision)")
    parser.add_argument("--games", type=int, default=20, help="games per commit, map and round (default 20)")
    parser.add_argument("--rounds", type=int, default=3, help="rounds (default 3)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--maps", nargs="+", default=MAPS)
    parser.add_argument("--bots", nargs="+", metavar="MAP:BOT:BOT[:LIMIT]", help="bot games instead (see above)")
    parser.add_argument("--same-process", action="store_true", help="alternate the trees inside this process")
    parser.add_argument("--chunks", type=int, default=1, help="with --same-process: parts per round (default 1)")
    args = parser.parse_args(argv)
    if args.chunks < 1 or args.games % args.chunks:
        parser.error(f"--chunks must be a positive divisor of --games ({args.games}), not {args.chunks}")
    if args.chunks > 1 and not args.same_process:
        parser.error("--chunks needs --same-process")
    if args.bots:
        args.maps = [bots_workload(b) for b in args.bots]
    print("$ python benchmarks/engine_history.py " + " ".join(argv if argv is not None else sys.argv[1:]))
    print(time.strftime("%a %b %d %H:%M:%S UTC %Y", time.gmtime()))
    print(uptime(), flush=True)
    with tempfile.TemporaryDirectory(prefix="engine-history-") as tmp:
        trees = [(c, *export(c, Path(tmp))) for c in args.commits]
        plays = [load_in_process(folder) for _, _, folder in trees] if args.same_process else None
        # results[map][commit index] -> list of play() results, one per round
        results = {m: [[] for _ in trees] for m in args.maps}
        n = len(trees)
        for r in range(args.rounds):
            for m in args.maps:
                if plays is None:
                    for k in range(n):
                        i = (k + r) % n
                        results[m][i].append(measure(trees[i][2], m, args.games, args.seed + r))
                    continue
                parts = [[] for _ in trees]
                rng = random.Random(args.seed + r)  # play()'s own seeding, split into parts
                size = args.games // args.chunks
                for _ in range(args.chunks):
                    part_seed = rng.randrange(2**31)
                    for k in range(n):
                        i = (k + r) % n
                        parts[i].append(plays[i](m, size, part_seed))
                for i in range(n):
                    results[m][i].append(merge(parts[i]))
            print(f"round {r + 1}/{args.rounds} done; {uptime().strip()}", flush=True)
    widths = (max(28, *map(len, args.maps)), 12, 8, 6, 9, 9, 9, 9, 8, 13, 5)
    head = ("map", "commit", "sha", "games", "cpu c/s", "min", "max", "wall c/s", "vs 1st", "outcomes", "same")
    print(" ".join(f"{h:<{w}}" if j < 3 else f"{h:>{w}}" for j, (h, w) in enumerate(zip(head, widths))))
    for m in args.maps:
        first = base = None
        for (name, sha, _), runs in zip(trees, results[m]):
            cps = [x["cycles"] / x["cpu"] for x in runs]
            base = base or cps
            wps = [x["cycles"] / x["wall"] for x in runs]
            digest = hashlib.sha256("".join(x["digest"] for x in runs).encode()).hexdigest()[:12]
            first = first or digest
            cells = (
                m,
                name,
                sha[:7],
                sum(x["games"] for x in runs),
                f"{statistics.median(cps):.0f}",
                f"{min(cps):.0f}",
                f"{max(cps):.0f}",
                f"{statistics.median(wps):.0f}",
                f"{statistics.median(c / b for c, b in zip(cps, base)):.3f}",
                digest,
                "yes" if digest == first else "NO",
            )
            print(" ".join(f"{c!s:<{w}}" if j < 3 else f"{c!s:>{w}}" for j, (c, w) in enumerate(zip(cells, widths))))
    print(uptime())
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Speed of bot games through the match loop, ours beside the reference Java microRTS in one run.

    python benchmarks/bots.py [--games 100] [--rounds 3] [--java] [--warmup 100] [--slow-games 5]
                              [--only NAME ...] [--profile] [--no-skip]

For each pairing it plays whole games with ``beclone.match.play_match``
(unit-type table 2, cancel-both, microRTS's cycle limits) and prints game
cycles per CPU second of this process and per wall-clock second. By default
the match loop fast-forwards over cycles in which no unit of either player is
idle (exact for bots that act only on idle units: the same games);
``--no-skip`` measures every cycle being simulated and every bot being asked.

``--java`` plays the same pairings on the reference engine in one warm JVM
(``benchmarks/java/Bench.java`` through ``benchmarks/javaref.py``, the Java
bots of microRTS and of the competition jars): ``--warmup`` games per pairing
first (JIT), then rounds alternating with ours so that both sides meet the same
machine load. Java's figures are per CPU second of its main thread (JIT and GC
threads excluded: the favourable figure for Java) and per wall-clock second;
``ratio`` is ours/Java per CPU second, ``wall r`` per wall-clock second. Java
runs every cycle (its loop has no fast-forward), so the ratio compares the two
engines playing the same games as each runs them best. ``same`` says whether
every game gave the same winner and length on both sides (deterministic
pairings only; ``-`` where the bots draw random numbers, which Java draws
unseeded). The classic bots are deterministic: all their games are one
distinct game, repeated for timing.

CoacAI and Mayari rows run when those bots are registered (``--slow-games``
games per round, they think longer) and print "not registered" otherwise.
``--profile`` adds the top functions by own CPU time for each pairing (cProfile).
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

from beclone.engine.maps import load_map
from beclone.match import play_match
from beclone.policy import PolicyError, make_policy

JAVA_CLASSES = {
    "WorkerRush": "ai.abstraction.WorkerRush",
    "LightRush": "ai.abstraction.LightRush",
    "HeavyRush": "ai.abstraction.HeavyRush",
    "RangedRush": "ai.abstraction.RangedRush",
    "WorkerDefense": "ai.abstraction.WorkerDefense",
    "LightDefense": "ai.abstraction.LightDefense",
    "RandomBiased": "ai.RandomBiasedAI",
    "CoacAI": "ai.coac.CoacAI",
    "Mayari": "mayariBot.mayari",
}
DETERMINISTIC = {"WorkerRush", "LightRush", "HeavyRush", "RangedRush", "WorkerDefense", "LightDefense"}
SLOW = {"CoacAI", "Mayari"}
# map, player 0, player 1, cycle limit
PAIRINGS = [
    ("8x8/basesWorkers8x8.xml", "WorkerRush", "WorkerRush", 3000),
    ("16x16/basesWorkers16x16.xml", "LightRush", "LightDefense", 3000),
    ("16x16/basesWorkers16x16.xml", "WorkerRush", "WorkerRush", 3000),
    ("8x8/basesWorkers8x8.xml", "WorkerDefense", "WorkerRush", 3000),
    ("8x8/basesWorkers8x8.xml", "RandomBiased", "RandomBiased", 3000),
    ("8x8/basesWorkers8x8A.xml", "CoacAI", "Mayari", 3000),
    ("16x16/basesWorkers16x16A.xml", "CoacAI", "Mayari", 4000),
]


def _noop(gs) -> None:
    pass


def play(map_name: str, a: str, b: str, games: int, max_cycles: int, skip: bool, seed: int = 0) -> dict:
    """Games between fresh bots: cycles, CPU and wall seconds, and each game's (winner, cycles)."""
    cycles = 0
    results = []
    c0, w0 = time.process_time(), time.perf_counter()
    for g in range(games):
        r = play_match(
            map_name,
            make_policy(a),
            make_policy(b),
            max_cycles=max_cycles,
            seed=seed + g,
            on_cycle=None if skip else _noop,
        )
        cycles += r.cycles
        results.append((r.winner, r.cycles))
    return {"cycles": cycles, "cpu": time.process_time() - c0, "wall": time.perf_counter() - w0, "results": results}


def profile(map_name: str, a: str, b: str, max_cycles: int, top: int = 14) -> str:
    prof = cProfile.Profile(time.process_time)  # CPU time: steadier on a shared machine
    prof.enable()
    for g in range(3):
        play_match(map_name, make_policy(a), make_policy(b), max_cycles=max_cycles, seed=g)
    prof.disable()
    out = io.StringIO()
    pstats.Stats(prof, stream=out).sort_stats("tottime").print_stats(top)
    lines = [ln for ln in out.getvalue().splitlines() if ln.strip()]
    start = next(i for i, ln in enumerate(lines) if ln.lstrip().startswith("ncalls"))
    return "\n".join(lines[start:])


def _missing(*names: str) -> list[str]:
    out = []
    for n in names:
        try:
            make_policy(n)
        except PolicyError:
            out.append(n)
    return out


WIDTHS = (48, 6, 9, 9, 9, 9, 6, 6, 5)


def _row(cells) -> str:
    return " ".join(f"{str(c):<{w}}" if i == 0 else f"{str(c):>{w}}" for i, (c, w) in enumerate(zip(cells, WIDTHS)))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--games", type=int, default=100, help="games per side and round (default 100)")
    ap.add_argument("--slow-games", type=int, default=5, help="the same for CoacAI and Mayari pairings (default 5)")
    ap.add_argument("--rounds", type=int, default=3, help="rounds, alternating ours and Java's (default 3)")
    ap.add_argument("--java", action="store_true", help="run the same pairings on Java microRTS beside ours")
    ap.add_argument("--warmup", type=int, default=100, help="Java games per pairing before timing (default 100)")
    ap.add_argument("--only", nargs="+", help="only pairings naming one of these bots")
    ap.add_argument("--profile", action="store_true", help="print the top functions per pairing")
    ap.add_argument("--no-skip", action="store_true", help="simulate and ask the bots every cycle")
    args = ap.parse_args(argv)
    make_policy("WorkerRush")  # import the bots before timing
    java = None
    if args.java:
        from benchmarks import javaref

        java = javaref.JavaSession()
    try:
        print(_row(("pairing", "games", "cpu c/s", "wall c/s", "Java cpu", "Java wall", "ratio", "wall r", "same")))
        for map_name, a, b, limit in PAIRINGS:
            if args.only and a not in args.only and b not in args.only:
                continue
            label = f"{a} vs {b} on {map_name.split('/')[-1]}"
            missing = _missing(a, b)
            if missing:
                print(f"{label:48} not registered: {', '.join(missing)}")
                continue
            slow = a in SLOW or b in SLOW
            games = args.slow_games if slow else args.games
            path = str(load_map(map_name).path)
            if java:
                java.request(
                    "games",
                    path,
                    JAVA_CLASSES[a],
                    JAVA_CLASSES[b],
                    max(1, args.warmup // 10 if slow else args.warmup),
                    limit,
                    2,
                    1,
                )
            ours = {"cycles": 0, "cpu": 0.0, "wall": 0.0, "games": 0}
            theirs = {"cycles": 0, "cpu": 0.0, "wall": 0.0, "games": 0}
            same = a in DETERMINISTIC and b in DETERMINISTIC
            for r in range(args.rounds):
                if java:
                    j = java.request("games", path, JAVA_CLASSES[a], JAVA_CLASSES[b], games, limit, 2, 1)
                    theirs["cycles"] += j["cycles"]
                    theirs["cpu"] += j["cpu_ns"] / 1e9
                    theirs["wall"] += j["ns"] / 1e9
                    theirs["games"] += j["games"]
                o = play(map_name, a, b, games, limit, not args.no_skip, seed=r * games)
                for k in ("cycles", "cpu", "wall"):
                    ours[k] += o[k]
                ours["games"] += games
                if java and same:
                    same = same and [tuple(x) for x in j["results"]] == o["results"]
            cps, wps = ours["cycles"] / ours["cpu"], ours["cycles"] / ours["wall"]
            jc = theirs["cycles"] / theirs["cpu"] if theirs["cpu"] else None
            jw = theirs["cycles"] / theirs["wall"] if theirs["wall"] else None
            print(
                _row(
                    (
                        label,
                        ours["games"],
                        f"{cps:,.0f}",
                        f"{wps:,.0f}",
                        f"{jc:,.0f}" if jc else "-",
                        f"{jw:,.0f}" if jw else "-",
                        f"{cps / jc:.2f}" if jc else "-",
                        f"{wps / jw:.2f}" if jw else "-",
                        ("yes" if same else "NO") if java and a in DETERMINISTIC and b in DETERMINISTIC else "-",
                    )
                )
            )
            if args.profile:
                print(profile(map_name, a, b, limit))
                print()
    finally:
        if java:
            java.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())

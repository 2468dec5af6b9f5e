"""Engine speed: random legal play (microRTS's RandomBiasedAI mirror), ours beside Java's in one run.

Every cycle, each player gives every idle unit of its own an action drawn from
the unit's legal list with weights attack/harvest/return 5 and move/produce/wait 1;
an action the ledger of reservations does not admit (all pending actions plus
this cycle's earlier picks, microRTS's ``ResourceUsage`` test as RandomBiasedAI
applies it) becomes ``wait(10)``. Both players choose on the same state, then
player 0's actions are issued, then player 1's, then the cycle runs, until game
over or the cycle limit (3000). The figures cover the engine and the sampling
together.

Usage::

    python benchmarks/engine.py [--games 100] [--rounds 3] [--java] [--warmup 100] [--skip] [--clone]
                                [--seed 0] [--maps 8x8/basesWorkers8x8.xml ...] [--profile]

``--java`` plays the same workload on the reference engine in one warm JVM
(``benchmarks/java/Bench.java`` through ``benchmarks/javaref.py``): Java's own
``ai.RandomBiasedAI`` for both players in microRTS's game loop, ``--warmup``
games first to warm the JIT, then rounds alternating with ours so that both
sides meet the same machine load. Java's generators are unseeded, so its games
are other random games of the same kind; the mean game length is printed for
both.

Each row: games, cycles per CPU second (ours: this process; Java: its main
thread, JIT and GC threads excluded, so Java's figure is the favourable one),
cycles per wall-clock second, and the ratio ours/Java of each (the CPU ratio
is the one that stays steady on a shared machine), plus a digest of our games'
outcomes (the same seed must give the same digest whatever the engine's speed:
a behaviour check). ``--skip`` adds rows that jump over cycles in which no unit
is idle and no action finishes (the same games, an event-driven loop).
``--clone`` adds a row timing ``GameState.clone`` on a mid-game state (the copy
searches make) beside Java's ``GameState.clone``.
"""

from __future__ import annotations

import argparse
import hashlib
import random
import sys
import time
from pathlib import Path

if __package__ in (None, ""):
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from beclone.engine.actions import ATTACK, HARVEST, NONE, RETURN, UnitAction
from beclone.engine.game import GameState
from beclone.engine.maps import load_map

MAPS = ["8x8/basesWorkers8x8.xml", "16x16/basesWorkers16x16.xml"]
MAX_CYCLES = 3000
BIASED = (ATTACK, HARVEST, RETURN)  # weight 5; move, produce and wait weigh 1
BIASED_WEIGHT = 5
WAIT10 = UnitAction(NONE, 10)
JAVA_RANDOM_BIASED = "ai.RandomBiasedAI"


def random_biased_actions(gs: GameState, player: int, rng: random.Random) -> list[tuple[int, UnitAction]]:
    """RandomBiasedAI's choice for every idle unit of ``player``, drawn from ``rng``."""
    if not gs.idle_count(player):
        return []
    ledger = gs.resource_usage()
    try_admit = ledger.try_admit
    money = gs.res
    usage = gs.usage
    legal_actions = gs.legal_actions
    draw = rng.random
    out = []
    for u in gs.idle_units(player):
        legal = legal_actions(u)
        # the biased types (attack, harvest, return) come first in a legal list, so the
        # weighted draw is a prefix of weight-5 entries followed by weight-1 entries
        n = len(legal)
        k = 0
        while legal[k].type in BIASED:  # the list ends with a wait, which is not biased
            k += 1
        r = draw() * (BIASED_WEIGHT * k + n - k)
        if r < BIASED_WEIGHT * k:
            a = legal[int(r / BIASED_WEIGHT)]
        else:
            i = k + int(r - BIASED_WEIGHT * k)
            a = legal[i if i < n else n - 1]
        cell, cost = usage(u, a)
        out.append((u.id, a if try_admit(cell, cost, player, money) else WAIT10))
    return out


def play(map_name: str, games: int, seed: int, skip: bool = False, max_cycles: int = MAX_CYCLES) -> dict:
    """Play ``games`` random-biased games on ``map_name``; cycles, CPU and wall seconds, and an outcome digest.

    With ``skip``, cycles in which no unit is idle and no action finishes are
    passed over with ``GameState.skip_quiet_cycles`` (the same games, faster).
    """
    game_map = load_map(map_name)
    rng = random.Random(seed)
    done = 0
    digest = hashlib.sha256()
    start, cpu_start = time.perf_counter(), time.process_time()
    for _ in range(games):
        gs = game_map.new_game(seed=rng.randrange(2**31))
        while True:
            if skip and not gs.idle_count(0) and not gs.idle_count(1):
                gs.skip_quiet_cycles(max_cycles)
                if gs.time >= max_cycles:
                    break
            a0 = random_biased_actions(gs, 0, rng)
            a1 = random_biased_actions(gs, 1, rng)
            if a0:
                gs.issue(0, a0)
            if a1:
                gs.issue(1, a1)
            if gs.cycle() or gs.time >= max_cycles:
                break
        done += gs.time
        digest.update(f"{gs.time},{gs.winner()},{gs.res},{len(gs.units)};".encode())
    return {
        "games": games,
        "cycles": done,
        "cpu": time.process_time() - cpu_start,
        "wall": time.perf_counter() - start,
        "digest": digest.hexdigest()[:12],
    }


def time_clones(map_name: str, at: int, copies: int, seed: int = 0) -> dict:
    """Seconds (CPU, wall) for ``copies`` clones of a random-biased game at cycle ``at``."""
    gs = load_map(map_name).new_game(seed=seed)
    rng = random.Random(seed)
    while gs.time < at and not gs.gameover():
        gs.issue(0, random_biased_actions(gs, 0, rng))
        gs.issue(1, random_biased_actions(gs, 1, rng))
        gs.cycle()
    c0, w0 = time.process_time(), time.perf_counter()
    for _ in range(copies):
        gs.clone()
    return {"copies": copies, "units": len(gs.units), "cpu": time.process_time() - c0, "wall": time.perf_counter() - w0}


class _Side:
    """Totals of one side over the rounds."""

    def __init__(self) -> None:
        self.games = self.cycles = 0
        self.cpu = self.wall = 0.0

    def add(self, games: int, cycles: int, cpu: float, wall: float) -> None:
        self.games += games
        self.cycles += cycles
        self.cpu += cpu
        self.wall += wall


def _row(cells: list, widths: list[int]) -> str:
    return " ".join(f"{str(c):>{w}}" if i else f"{str(c):<{w}}" for i, (c, w) in enumerate(zip(cells, widths)))


WIDTHS = [8, 28, 6, 9, 9, 9, 9, 7, 7, 9, 13]
HEADER = [
    "loop",
    "map",
    "games",
    "cpu c/s",
    "wall c/s",
    "Java cpu",
    "Java wall",
    "ratio",
    "wall r",
    "mean len",
    "outcomes",
]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--games", type=int, default=100, help="games per side and round (default 100)")
    parser.add_argument("--rounds", type=int, default=3, help="rounds, alternating ours and Java's (default 3)")
    parser.add_argument("--java", action="store_true", help="run the same workload on Java microRTS beside ours")
    parser.add_argument("--warmup", type=int, default=100, help="Java games per map before timing (default 100)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--maps", nargs="+", default=MAPS)
    parser.add_argument("--skip", action="store_true", help="also measure with quiet cycles skipped (same games)")
    parser.add_argument("--clone", action="store_true", help="also time GameState.clone on a mid-game state")
    parser.add_argument("--profile", action="store_true", help="print a cProfile of the first map instead")
    args = parser.parse_args(argv)
    if args.profile:
        import cProfile
        import pstats

        prof = cProfile.Profile(time.process_time)  # CPU time: steadier on a shared machine
        prof.runcall(play, args.maps[0], args.games, args.seed)
        pstats.Stats(prof).sort_stats("tottime").print_stats(20)
        return 0
    java = None
    if args.java:
        from benchmarks import javaref

        java = javaref.JavaSession()
    try:
        print(_row(HEADER, WIDTHS))
        for name in args.maps:
            path = str(load_map(name).path) if java else name
            if java:
                java.request("games", path, JAVA_RANDOM_BIASED, JAVA_RANDOM_BIASED, args.warmup, MAX_CYCLES, 2, 1)
            for skip in (False, True) if args.skip else (False,):
                ours, theirs = _Side(), _Side()
                digest = hashlib.sha256()
                for r in range(args.rounds):
                    if java:
                        j = java.request(
                            "games", path, JAVA_RANDOM_BIASED, JAVA_RANDOM_BIASED, args.games, MAX_CYCLES, 2, 1
                        )
                        theirs.add(j["games"], j["cycles"], j["cpu_ns"] / 1e9, j["ns"] / 1e9)
                    o = play(name, args.games, args.seed + r, skip=skip)
                    ours.add(o["games"], o["cycles"], o["cpu"], o["wall"])
                    digest.update(o["digest"].encode())
                cps, wps = ours.cycles / ours.cpu, ours.cycles / ours.wall
                jc = theirs.cycles / theirs.cpu if theirs.cpu else None
                jw = theirs.cycles / theirs.wall if theirs.wall else None
                length = f"{ours.cycles / ours.games:.0f}" + (f"/{theirs.cycles / theirs.games:.0f}" if java else "")
                print(
                    _row(
                        [
                            "skipping" if skip else "every",
                            name,
                            ours.games,
                            f"{cps:.0f}",
                            f"{wps:.0f}",
                            f"{jc:.0f}" if jc else "-",
                            f"{jw:.0f}" if jw else "-",
                            f"{cps / jc:.2f}" if jc else "-",
                            f"{wps / jw:.2f}" if jw else "-",
                            length,
                            digest.hexdigest()[:12],
                        ],
                        WIDTHS,
                    )
                )
            if args.clone:
                at, copies = 300, 20000
                mine = time_clones(name, at, copies, args.seed)
                line = f"clone    {name:<28} {mine['units']} units at t={at}: ours {mine['cpu'] / copies * 1e6:.1f} us"
                if java:
                    java.request("clone", path, at, copies)  # warm-up
                    j = java.request("clone", path, at, copies)
                    jus = j["cpu_ns"] / copies / 1e3
                    line += f", Java {jus:.1f} us ({j['units']} units), ratio {jus / (mine['cpu'] / copies * 1e6):.2f}"
                print(line + " (CPU time per copy)")
    finally:
        if java:
            java.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())

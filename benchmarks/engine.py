"""Engine speed: cycles per second of random-action games, like microRTS's RandomBiasedAI mirror.

Every cycle, each player gives every idle unit of its own an action drawn from
the unit's legal list with weights attack/harvest/return 5 and move/produce/wait 1;
an action that clashes with the reservations accumulated so far (all pending
actions plus this cycle's earlier picks, microRTS's ``ResourceUsage``
consistency test) becomes ``wait(10)``. Both players choose on the same state,
then player 0's actions are issued, then player 1's, then the cycle runs. Games
restart at game over or at the cycle limit until the cycle count is reached.
The figures cover the engine and the sampling together.

Usage::

    python3 benchmarks/engine.py [--cycles 200000] [--seed 0] [--skip] [--maps 8x8/basesWorkers8x8.xml ...]

"every" rows ask both players and run ``cycle()`` on every single cycle, like
microRTS's game loop; "skipping" rows (``--skip``) jump over cycles in which no
unit is idle and no action finishes, which plays exactly the same games (the
outcome digests match).

Prints one row per map: cycles/s (wall clock), cycles per CPU second (steadier
on a shared machine), games/s, games played, mean game length, the
Java figure and our share of it, and a digest of the games' outcomes (the same
seed must give the same digest whatever the engine's speed: a behaviour check).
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

from beclone.engine.actions import ATTACK, HARVEST, MOVE, NONE, PRODUCE, RETURN, UnitAction
from beclone.engine.game import GameState
from beclone.engine.maps import load_map

JAVA_CYCLES_PER_S = {"8x8/basesWorkers8x8.xml": 182_000, "16x16/basesWorkers16x16.xml": 88_000}
BIASED = (ATTACK, HARVEST, RETURN)  # weight 5; move, produce and wait weigh 1
BIASED_WEIGHT = 5
WAIT10 = UnitAction(NONE, 10)


def random_biased_actions(gs: GameState, player: int, rng: random.Random) -> list[tuple[int, UnitAction]]:
    """RandomBiasedAI's choice for every idle unit of ``player``, drawn from ``rng``."""
    if not gs.idle_count(player):
        return []
    pending = gs.pending
    idle = [u for u in gs.units if u._player == player and u._id not in pending]
    cells = set(gs.reserved_cells())
    money = [gs.reserved_money(p) for p in range(len(gs.res))]
    res = gs.res
    out = []
    for u in idle:
        legal = gs.legal_actions(u)
        # the biased types (attack, harvest, return) come first in a legal list, so the
        # weighted draw is a prefix of weight-5 entries followed by weight-1 entries
        k = 0
        n = len(legal)
        while k < n and legal[k].type in BIASED:
            k += 1
        r = rng.random() * (BIASED_WEIGHT * k + n - k)
        i = int(r / BIASED_WEIGHT) if r < BIASED_WEIGHT * k else k + int(r - BIASED_WEIGHT * k)
        a = legal[min(i, n - 1)]
        t = a.type
        cell, cost = -1, 0
        if t == MOVE or t == PRODUCE:
            cell, cost = gs.usage(u, a)
        clash = cell >= 0 and cell in cells
        if not clash:
            for p, m in enumerate(money):
                if m and (cost if p == player else 0) + m > res[p]:
                    clash = True
                    break
        if clash:
            out.append((u._id, WAIT10))
            continue
        if cell >= 0:
            cells.add(cell)
        if cost:
            money[player] += cost
        out.append((u._id, a))
    return out


def run(map_name: str, cycles: int, seed: int, max_cycles: int = 3000, skip: bool = False) -> dict:
    """Play random-biased games on ``map_name`` until ``cycles`` cycles have run.

    With ``skip``, cycles in which no unit is idle and no action finishes are
    passed over with ``GameState.skip_quiet_cycles`` (the same games, faster).
    """
    game_map = load_map(map_name)
    rng = random.Random(seed)
    done = games = 0
    digest = hashlib.sha256()
    start, cpu_start = time.perf_counter(), time.process_time()
    while done < cycles:
        gs = game_map.new_game(seed=rng.randrange(2**31))
        games += 1
        while True:
            if skip and not gs.idle_count(0) and not gs.idle_count(1):
                done += gs.skip_quiet_cycles(min(max_cycles, gs.time + cycles - done))
                if gs.time >= max_cycles or done >= cycles:
                    break
            a0 = random_biased_actions(gs, 0, rng)
            a1 = random_biased_actions(gs, 1, rng)
            if a0:
                gs.issue(0, a0)
            if a1:
                gs.issue(1, a1)
            over = gs.cycle()
            done += 1
            if over or gs.time >= max_cycles or done >= cycles:
                break
        digest.update(f"{gs.time},{gs.winner()},{gs.res},{len(gs.units)};".encode())
    elapsed = time.perf_counter() - start
    cpu = time.process_time() - cpu_start
    return {
        "map": map_name,
        "cycles": done,
        "seconds": elapsed,
        "cpu_seconds": cpu,
        "games": games,
        "digest": digest.hexdigest()[:12],
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cycles", type=int, default=200_000, help="cycles per map (default 200000)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--maps", nargs="+", default=list(JAVA_CYCLES_PER_S))
    parser.add_argument(
        "--skip", action="store_true", help="also measure with quiet cycles skipped (same games, event-driven loop)"
    )
    parser.add_argument("--profile", action="store_true", help="print a cProfile of the first map instead")
    args = parser.parse_args(argv)
    if args.profile:
        import cProfile
        import pstats

        prof = cProfile.Profile()
        prof.runcall(run, args.maps[0], args.cycles, args.seed)
        pstats.Stats(prof).sort_stats("tottime").print_stats(15)
        return 0
    header = ("loop", "map", "cycles/s", "cpu c/s", "games/s", "games", "mean len", "Java", "ratio", "outcomes")
    print("{:<8} {:<28} {:>9} {:>9} {:>8} {:>6} {:>8} {:>7} {:>6} {:>12}".format(*header))
    for skip in (False, True) if args.skip else (False,):
        for name in args.maps:
            r = run(name, args.cycles, args.seed, skip=skip)
            cps = r["cycles"] / r["seconds"]
            java = JAVA_CYCLES_PER_S.get(name)
            row = (
                "skipping" if skip else "every",
                name,
                f"{cps:.0f}",
                f"{r['cycles'] / r['cpu_seconds']:.0f}",
                f"{r['games'] / r['seconds']:.1f}",
                r["games"],
                f"{r['cycles'] / r['games']:.0f}",
                java or "-",
                f"{cps / java:.2f}" if java else "-",
                r["digest"],
            )
            print("{:<8} {:<28} {:>9} {:>9} {:>8} {:>6} {:>8} {:>7} {:>6} {:>12}".format(*row))
    return 0


if __name__ == "__main__":
    sys.exit(main())

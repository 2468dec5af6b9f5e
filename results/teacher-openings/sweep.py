"""Settings of a scripted teacher against a few opponents, every game opened by seeded random play.

    python results/teacher-openings/sweep.py SPEC [SPEC ...] [--opponents A,B] [--maps M,N]
                                             [--games 10] [--opening 20] [--seed 7] [--workers 1]

Each SPEC (``CompetitionExpert``, ``CompetitionExpert(wave=4)``) plays ``--games`` games against each
opponent on each map, seats swapped (seat 0 for the even games), each game with its own seed
derived from ``--seed``, the opponent, the map and the game's number, so every spec meets the same
openings. Printed: the command, then per spec its wins-draws-losses per map and opponent and its
wins in all, and the count of distinct games (digests) it played.
"""

from __future__ import annotations

import argparse
import hashlib
import shlex
import sys
import time
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

MAPS = {"8x8/basesWorkers8x8A.xml": 3000, "8x8/FourBasesWorkers8x8.xml": 3000, "NoWhereToRun9x8.xml": 4000}


def game_seed(seed: int, opponent: str, game_map: str, i: int) -> int:
    h = hashlib.sha256(f"teacher-openings {seed} {opponent} {game_map} {i}".encode()).digest()
    return int.from_bytes(h[:4], "big") >> 1


def play(task: dict[str, Any]) -> dict[str, Any]:
    from beclone.match import Match
    from beclone.policy import make_policy

    me, other = make_policy(task["spec"]), make_policy(task["opponent"])
    seat = task["seat"]
    m = Match(
        task["map"],
        (me, other) if seat == 0 else (other, me),
        max_cycles=task["max_cycles"],
        utt=2,
        conflicts="cancel-both",
        seed=task["seed"],
        opening=task["opening"],
    )
    r = m.play()
    outcome = "D" if r.winner == -1 else ("W" if r.winner == seat else "L")
    return {**task, "outcome": outcome, "digest": r.digest, "fault": r.fault}


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("specs", nargs="+")
    ap.add_argument("--opponents", default="CoacAI,Mayari,WorkerRush,LightRush")
    ap.add_argument("--maps", default="8x8/basesWorkers8x8A.xml,8x8/FourBasesWorkers8x8.xml")
    ap.add_argument("--games", type=int, default=10)
    ap.add_argument("--opening", type=int, default=20)
    ap.add_argument("--seed", type=int, default=7)
    ap.add_argument("--workers", type=int, default=1)
    args = ap.parse_args(argv)
    maps = [m for m in args.maps.split(",") if m]
    bad = [m for m in maps if m not in MAPS]
    if bad:
        ap.error(f"--maps: expected some of {', '.join(MAPS)}, got {bad[0]!r}")
    if args.games < 2 or args.games % 2:
        ap.error(f"--games: expected an even number of at least 2, got {args.games}")
    opponents = [o for o in args.opponents.split(",") if o]
    from beclone.policy import make_policy

    for spec in args.specs + opponents:
        make_policy(spec)  # a bad spec stops the sweep before any game
    tasks = [
        {
            "spec": spec,
            "opponent": opp,
            "map": m,
            "seat": i % 2,
            "seed": game_seed(args.seed, opp, m, i),
            "max_cycles": MAPS[m],
            "opening": args.opening,
        }
        for spec in args.specs
        for m in maps
        for opp in opponents
        for i in range(args.games)
    ]
    t0 = time.perf_counter()
    if args.workers > 1:
        from concurrent.futures import ProcessPoolExecutor

        with ProcessPoolExecutor(args.workers) as ex:
            results = list(ex.map(play, tasks, chunksize=2))
    else:
        results = [play(t) for t in tasks]
    print("$ python results/teacher-openings/sweep.py " + " ".join(shlex.quote(a) for a in argv))
    print(
        f"{len(results)} games in {time.perf_counter() - t0:.0f} s; {args.games} per spec, opponent and map, seats swapped"
    )
    short = {m: Path(m).name.removesuffix(".xml") for m in maps}
    print()
    print("spec | " + " | ".join(f"{short[m]} {o}" for m in maps for o in opponents) + " | wins | distinct | faults")
    for spec in args.specs:
        rs = [r for r in results if r["spec"] == spec]
        cells = []
        for m in maps:
            for o in opponents:
                c = [r["outcome"] for r in rs if r["map"] == m and r["opponent"] == o]
                cells.append(f"{c.count('W')}-{c.count('D')}-{c.count('L')}")
        wins = sum(r["outcome"] == "W" for r in rs)
        distinct = len({r["digest"] for r in rs})
        faults = sum(bool(r["fault"]) for r in rs)
        print(f"{spec} | " + " | ".join(cells) + f" | {wins}/{len(rs)} | {distinct} | {faults}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

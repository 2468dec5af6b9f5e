"""Mayari beside the reference jar: results per pairing, distinct games, decision times and speed, in one run.

    python benchmarks/mayari.py [--seeds 5] [--maps MAP ...] [--opponents NAME ...] [--speed-games 3]
                                [--rounds 2] [--warmup 10]

**Agreement.** For each map, classic opponent and seat, our Mayari plays
``--seeds`` games (seeds 0, 1, ...: the policy's and the game's) and the jar's
``mayariBot.mayari`` as many against microRTS's own bot
(``benchmarks/java/DigestGames.java``; its direction shuffles are unseeded).
Each side's row gives Mayari's wins-draws-losses and the number of distinct
games among its games (a game is told apart by a CRC-32 of every state after
every cycle, unit IDs left out, computed the same way on both sides); ``both``
counts the distinct games that both sides played, state for state.

**Decision time.** Mean and worst wall-clock time of one Mayari decision over
every game on the 16x16 map, ours (the match loop's timing of ``act``) and the
jar's (``getAction``, in the same games).

**Speed.** Mayari against a classic bot, whole games: game cycles per CPU second
of this process against the jar's per CPU second of its main thread in one warm
JVM (``benchmarks/java/Bench.java``, ``--warmup`` games per pairing first),
rounds alternating so that both sides meet the same machine load; ``ratio`` is
ours / Java (above 1: ours is faster).
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
import zlib
from pathlib import Path

if __package__ in (None, ""):
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from beclone.engine.maps import load_map
from beclone.match import play_match
from beclone.policy import make_policy
from benchmarks import javaref

JAVA_CLASSES = {
    "Mayari": "mayariBot.mayari",
    "WorkerRush": "ai.abstraction.WorkerRush",
    "LightRush": "ai.abstraction.LightRush",
    "HeavyRush": "ai.abstraction.HeavyRush",
    "RangedRush": "ai.abstraction.RangedRush",
    "WorkerDefense": "ai.abstraction.WorkerDefense",
    "LightDefense": "ai.abstraction.LightDefense",
}
MAPS = {"8x8/basesWorkers8x8A.xml": 3000, "16x16/basesWorkers16x16A.xml": 4000, "NoWhereToRun9x8.xml": 4000}
OPPONENTS = ["WorkerRush", "LightRush", "HeavyRush", "RangedRush", "WorkerDefense", "LightDefense"]
TIMED_MAP = "16x16/basesWorkers16x16A.xml"
SPEED_OPPONENTS = ["WorkerRush", "LightRush"]


class DigestSession:
    """One warm JVM running ``DigestGames``: send a command, get its JSON answer."""

    def __init__(self) -> None:
        cmd = javaref.java_command("DigestGames", harness=("DigestGames",))
        self._proc = subprocess.Popen(
            cmd, cwd=javaref.ROOT, stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True
        )

    def games(self, path: str, ai0: str, ai1: str, games: int, limit: int, seat: int) -> list[dict]:
        proc = self._proc
        proc.stdin.write(f"games {path} {ai0} {ai1} {games} {limit} {seat}\n")
        proc.stdin.flush()
        answer = json.loads(proc.stdout.readline() or '{"error":"the Java harness stopped answering"}')
        if "error" in answer:
            raise RuntimeError(f"DigestGames: {answer['error']}")
        return answer["games"]

    def close(self) -> None:
        if self._proc.poll() is None:
            self._proc.stdin.write("quit\n")
            self._proc.stdin.flush()
            self._proc.wait(timeout=10)


def state_line(gs) -> str:
    """A state as ``DigestGames`` writes it: no unit IDs."""
    units = "".join(f"{u.type.name},{u.player},{u.x},{u.y},{u.hp},{u.resources};" for u in gs.units)
    return f"{gs.time};{list(gs.res)};{units}"


def our_games(map_name: str, opponent: str, seat: int, seeds: int, limit: int) -> list[dict]:
    """Our Mayari in ``seat`` against ``opponent``, one game per seed."""
    out = []
    for s in range(seeds):
        acc = [0]

        def on_cycle(gs, acc=acc):
            acc[0] = zlib.crc32(state_line(gs).encode(), acc[0])

        bots = [make_policy("Mayari", seed=s), make_policy(opponent)]
        if seat == 1:
            bots.reverse()
        r = play_match(map_name, *bots, max_cycles=limit, seed=s, on_cycle=on_cycle)
        me = r.players[seat]
        out.append(
            {
                "winner": r.winner,
                "cycles": r.cycles,
                "crc": acc[0],
                "dec_n": me.decisions,
                "dec_ns": me.mean_decision_ms * me.decisions * 1e6,
                "dec_max_ns": me.max_decision_ms * 1e6,
                "reason": r.reason,
            }
        )
    return out


def wdl(games: list[dict], seat: int) -> str:
    w = sum(g["winner"] == seat for g in games)
    d = sum(g["winner"] == -1 for g in games)
    return f"{w}-{d}-{len(games) - w - d}"


def speed(map_name: str, opponent: str, games: int, rounds: int, warmup: int, bench) -> tuple[float, float, int]:
    """(our cycles per CPU second, Java's, games per side) for Mayari (player 0) against ``opponent``."""
    limit = MAPS.get(map_name, 3000)
    path = str(load_map(map_name).path)
    ai0, ai1 = JAVA_CLASSES["Mayari"], JAVA_CLASSES[opponent]
    bench.request("games", path, ai0, ai1, warmup, limit, 2, 1)
    ours_c = ours_t = java_c = java_t = 0.0
    for r in range(rounds):
        j = bench.request("games", path, ai0, ai1, games, limit, 2, 1)
        java_c += j["cycles"]
        java_t += j["cpu_ns"] / 1e9
        c0 = time.process_time()
        for g in range(games):
            res = play_match(
                map_name, make_policy("Mayari", seed=r * games + g), make_policy(opponent), max_cycles=limit, seed=g
            )
            ours_c += res.cycles
        ours_t += time.process_time() - c0
    return ours_c / ours_t, java_c / java_t, games * rounds


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=5, help="games per pairing and seat on each side (default 5)")
    ap.add_argument("--maps", nargs="+", default=list(MAPS), help="maps (default: the three of the agreement)")
    ap.add_argument("--opponents", nargs="+", default=OPPONENTS, help="classic bots (default: six)")
    ap.add_argument("--speed-games", type=int, default=3, help="games per round and side for speed (default 3)")
    ap.add_argument("--rounds", type=int, default=2, help="speed rounds, alternating ours and Java's (default 2)")
    ap.add_argument("--warmup", type=int, default=10, help="Java games per speed pairing before timing (default 10)")
    args = ap.parse_args(argv)
    reason = javaref.unavailable_reason()
    if reason:
        print(f"error: Java is needed for the side-by-side figures: {reason}", file=sys.stderr)
        return 2
    for name in args.maps:
        load_map(name)  # a bad map name fails here, before anything runs
    unknown = [o for o in args.opponents if o not in JAVA_CLASSES]
    if unknown:
        print(f"error: --opponents: no Java class known for {', '.join(unknown)}", file=sys.stderr)
        return 2
    digest = DigestSession()
    timed = {"ours": [0, 0.0, 0.0], "java": [0, 0.0, 0.0]}  # decisions, total ns, worst ns
    totals = {"ours": 0, "java": 0, "both": 0, "games": 0}
    try:
        head = f"{'map':28} {'opponent':14} {'seat':>4} {'ours W-D-L':>11} {'Java W-D-L':>11}"
        print(f"{head} {'ours dist':>9} {'Java dist':>9} {'both':>5}")
        for map_name in args.maps:
            limit = MAPS.get(map_name, 3000)
            path = str(load_map(map_name).path)
            for opp in args.opponents:
                for seat in (0, 1):
                    ours = our_games(map_name, opp, seat, args.seeds, limit)
                    ais = [JAVA_CLASSES["Mayari"], JAVA_CLASSES[opp]]
                    if seat == 1:
                        ais.reverse()
                    java = digest.games(path, *ais, args.seeds, limit, seat)
                    mine = {g["crc"] for g in ours}
                    theirs = {g["crc"] for g in java}
                    both = len(mine & theirs)
                    totals["ours"] += len(mine)
                    totals["java"] += len(theirs)
                    totals["both"] += both
                    totals["games"] += len(ours)
                    if map_name == TIMED_MAP:
                        for side, games in (("ours", ours), ("java", java)):
                            for g in games:
                                timed[side][0] += g["dec_n"]
                                timed[side][1] += g["dec_ns"]
                                timed[side][2] = max(timed[side][2], g["dec_max_ns"])
                    row = f"{map_name.split('/')[-1]:28} {opp:14} {seat:>4} {wdl(ours, seat):>11} {wdl(java, seat):>11}"
                    print(f"{row} {len(mine):>9} {len(theirs):>9} {both:>5}", flush=True)
                    crashed = [g for g in ours if g["reason"] not in ("elimination", "time_limit")]
                    if crashed:
                        print(f"  our games ended by {sorted({g['reason'] for g in crashed})}")
        print(
            f"games per side: {totals['games']}; distinct games: ours {totals['ours']}, Java {totals['java']}, "
            f"played by both {totals['both']}"
        )
        if TIMED_MAP in args.maps:
            for side in ("ours", "java"):
                n, total, worst = timed[side]
                print(
                    f"decision time on {TIMED_MAP.split('/')[-1]} ({side}, wall clock): mean "
                    f"{total / max(n, 1) / 1e6:.2f} ms, worst {worst / 1e6:.1f} ms over {n} decisions"
                )
    finally:
        digest.close()
    if args.speed_games > 0:
        with javaref.JavaSession() as bench:
            print(f"\n{'speed: Mayari (p0) vs':40} {'games':>5} {'ours c/s':>9} {'Java c/s':>9} {'ratio':>6}")
            for map_name in args.maps:
                for opp in SPEED_OPPONENTS:
                    ours, theirs, n = speed(map_name, opp, args.speed_games, args.rounds, args.warmup, bench)
                    label = f"{opp} on {map_name.split('/')[-1]}"
                    print(f"{label:40} {n:>5} {ours:>9,.0f} {theirs:>9,.0f} {ours / theirs:>6.2f}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())

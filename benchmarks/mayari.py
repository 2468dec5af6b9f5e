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

**Decision time.** Mean and worst time of one Mayari decision over every game
on each map, ours (``act``: wall clock as the match loop times it, and
CPU time of this process) and the jar's (``getAction``: wall clock, and CPU
time of the main thread). On a loaded machine the wall-clock worst case
includes waits for a core; the CPU time does not.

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
from beclone.policy import make_policy, policy_name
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
#: cycle limits of other maps, by width (microRTS's usual ones); others get 3000
LIMITS = {24: 5000, 32: 6000, 64: 8000}
OPPONENTS = ["WorkerRush", "LightRush", "HeavyRush", "RangedRush", "WorkerDefense", "LightDefense"]
SPEED_OPPONENTS = ["WorkerRush", "LightRush"]


def limit_of(map_name: str) -> int:
    return MAPS.get(map_name) or LIMITS.get(load_map(map_name).width, 3000)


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


class CpuTimed:
    """A policy whose ``act`` calls are timed in CPU time of this process (total and worst, seconds)."""

    def __init__(self, policy) -> None:
        self.policy = policy
        self.name = policy_name(policy)
        self.total = 0.0
        self.worst = 0.0

    def reset(self, player, view) -> None:
        self.policy.reset(player, view)

    def act(self, view):
        c0 = time.process_time()
        out = self.policy.act(view)
        dt = time.process_time() - c0
        self.total += dt
        self.worst = max(self.worst, dt)
        return out


def our_games(map_name: str, opponent: str, seat: int, seeds: int, limit: int) -> list[dict]:
    """Our Mayari in ``seat`` against ``opponent``, one game per seed."""
    out = []
    for s in range(seeds):
        acc = [0]

        def on_cycle(gs, acc=acc):
            acc[0] = zlib.crc32(state_line(gs).encode(), acc[0])

        timer = CpuTimed(make_policy("Mayari", seed=s))
        bots = [timer, make_policy(opponent)]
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
                "dec_cpu_ns": timer.total * 1e9,
                "dec_cpu_max_ns": timer.worst * 1e9,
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
    limit = limit_of(map_name)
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
    # per map and side: decisions, wall ns, worst wall ns, CPU ns, worst CPU ns
    timed = {m: {"ours": [0, 0.0, 0.0, 0.0, 0.0], "java": [0, 0.0, 0.0, 0.0, 0.0]} for m in args.maps}
    totals = {"ours": 0, "java": 0, "both": 0, "games": 0}
    try:
        head = f"{'map':28} {'opponent':14} {'seat':>4} {'ours W-D-L':>11} {'Java W-D-L':>11}"
        print(f"{head} {'ours dist':>9} {'Java dist':>9} {'both':>5}")
        for map_name in args.maps:
            limit = limit_of(map_name)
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
                    for side, games in (("ours", ours), ("java", java)):
                        acc = timed[map_name][side]
                        for g in games:
                            acc[0] += g["dec_n"]
                            acc[1] += g["dec_ns"]
                            acc[2] = max(acc[2], g["dec_max_ns"])
                            acc[3] += g["dec_cpu_ns"]
                            acc[4] = max(acc[4], g["dec_cpu_max_ns"])
                    row = f"{map_name.split('/')[-1]:28} {opp:14} {seat:>4} {wdl(ours, seat):>11} {wdl(java, seat):>11}"
                    print(f"{row} {len(mine):>9} {len(theirs):>9} {both:>5}", flush=True)
                    crashed = [g for g in ours if g["reason"] not in ("elimination", "time_limit")]
                    if crashed:
                        print(f"  our games ended by {sorted({g['reason'] for g in crashed})}")
        print(
            f"games per side: {totals['games']}; distinct games: ours {totals['ours']}, Java {totals['java']}, "
            f"played by both {totals['both']}"
        )
        for map_name in args.maps:
            for side in ("ours", "java"):
                n, total, worst, cpu, cpu_worst = timed[map_name][side]
                print(
                    f"decision time on {map_name.split('/')[-1]} ({side}, {n} decisions): wall clock mean "
                    f"{total / max(n, 1) / 1e6:.2f} ms, worst {worst / 1e6:.1f} ms; CPU mean "
                    f"{cpu / max(n, 1) / 1e6:.2f} ms, worst {cpu_worst / 1e6:.1f} ms"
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

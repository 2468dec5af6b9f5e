"""CoacAI beside the reference jar: results per pairing, distinct games, decision times and speed, in one run.

    python benchmarks/coac.py [--seeds 3] [--java] [--speed-rounds 3] [--speed-games 3] [--warmup 20]

**Agreement.** Our CoacAI plays the classic bots (WorkerRush, LightRush,
HeavyRush, RangedRush, WorkerDefense, LightDefense) on three maps, in both
seats, ``--seeds`` games per pairing (the bot's seed and the game's seed are
the game's index); with ``--java`` the jar's CoacAI plays the same pairings
as many times (its one random choice is unseeded) on the reference engine
(``benchmarks/java/CoacGames.java``). Each row gives CoacAI's wins, draws and
losses on both sides, the count of distinct games on each side (games are
told apart by a CRC-32 of every state after every cycle, computed the same
way on both sides), how many of our games made a random draw ("drawing")
and how many of Java's games are move for move one of ours ("shared"). Where
ours never draws, its games are one game, and Java, which plays the same
decisions until its first draw, must play exactly that game every time: the
total line counts those pairings and how many of them hold.

**Decision time** of our CoacAI over every game on the 16x16 map, mean and
worst, in wall-clock time per ``act`` call (as the match loop times it for
its time budget: on a loaded machine it includes time the process was not
running) and in CPU time of the thread; beside the same two figures for the
jar's ``getAction`` in its games of the same pairings.

**Speed.** CoacAI against WorkerRush (8x8) and LightRush (16x16): game cycles
per CPU second of this process, beside Java's per CPU second of its main
thread (JIT and GC threads excluded: the favourable figure for Java), in
rounds that alternate the two sides (``benchmarks/java/Bench.java`` in one warm
JVM). Both loops ask both bots every cycle. The games are not the same games
(CoacAI's draws differ), so the ratio compares cycles of games of one kind.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import time
import zlib
from collections import Counter
from pathlib import Path

if __package__ in (None, ""):
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from agents.coac import CoacAI
from beclone.engine.maps import load_map
from beclone.match import play_match
from beclone.policy import make_policy

MAPS = [("8x8/basesWorkers8x8A.xml", 3000), ("16x16/basesWorkers16x16A.xml", 4000), ("NoWhereToRun9x8.xml", 3000)]
OPPONENTS = ["WorkerRush", "LightRush", "HeavyRush", "RangedRush", "WorkerDefense", "LightDefense"]
JAVA = {name: f"ai.abstraction.{name}" for name in OPPONENTS} | {"CoacAI": "ai.coac.CoacAI"}
TIMED_MAP = "16x16/basesWorkers16x16A.xml"
SPEED = [("8x8/basesWorkers8x8A.xml", "WorkerRush", 3000), ("16x16/basesWorkers16x16A.xml", "LightRush", 4000)]


def state_text(gs) -> str:
    """One state as the digest reads it (the same text ``CoacGames.java`` writes)."""
    units = "".join(f"{u.id},{u.type.name},{u.player},{u.x},{u.y},{u.hp},{u.resources};" for u in gs.units)
    return f"{gs.time};{gs.res[0]},{gs.res[1]};{units}"


class _Counting(CoacAI):
    """CoacAI that counts its random draws and the CPU time of its decisions (this thread's)."""

    draws = 0
    cpu_sum = cpu_max = 0.0

    def random_direction(self, unit) -> int:
        self.draws += 1
        return super().random_direction(unit)

    def act(self, view):
        c0 = time.thread_time()
        out = super().act(view)
        dt = time.thread_time() - c0
        self.cpu_sum += dt
        self.cpu_max = max(self.cpu_max, dt)
        return out


def play_ours(map_name: str, seat: int, opponent: str, seed: int, limit: int) -> dict:
    """One game of our CoacAI in ``seat``: outcome for CoacAI, cycles, digest, random draws, decision times (ms)."""
    acc = [0]

    def on_cycle(gs) -> None:
        acc[0] = zlib.crc32(state_text(gs).encode(), acc[0])

    coac = _Counting(seed=seed)
    bots = [coac, make_policy(opponent)]
    if seat:
        bots.reverse()
    r = play_match(map_name, *bots, max_cycles=limit, seed=seed, on_cycle=on_cycle)
    me = r.players[seat]
    return {
        "outcome": _outcome(r.winner, seat),
        "cycles": r.cycles,
        "crc": acc[0],
        "fault": r.fault,
        "draws": coac.draws,
        "decisions": me.decisions,
        "mean_ms": me.mean_decision_ms,
        "max_ms": me.max_decision_ms,
        "cpu_sum_ms": coac.cpu_sum * 1e3,
        "cpu_max_ms": coac.cpu_max * 1e3,
    }


def _outcome(winner: int, seat: int) -> str:
    return "D" if winner < 0 else "W" if winner == seat else "L"


class Harness:
    """One warm JVM running a harness of ``benchmarks/java`` that answers one JSON line per command line."""

    def __init__(self, main: str):
        from benchmarks import javaref

        cmd = javaref.java_command(main, harness=(main,))
        self.proc = subprocess.Popen(
            cmd, cwd=javaref.ROOT, stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True
        )

    def request(self, *words: object) -> dict:
        self.proc.stdin.write(" ".join(map(str, words)) + "\n")
        self.proc.stdin.flush()
        line = self.proc.stdout.readline()
        if not line:
            raise RuntimeError(f"the Java harness stopped answering (status {self.proc.poll()})")
        answer = json.loads(line)
        if "error" in answer:
            raise RuntimeError(f"Java harness: {answer['error']}")
        return answer

    def close(self) -> None:
        if self.proc.poll() is None:
            self.proc.stdin.write("quit\n")
            self.proc.stdin.flush()
            self.proc.wait(timeout=30)


def play_java(harness: Harness, map_name: str, seat: int, opponent: str, games: int, limit: int) -> list[dict]:
    names = [JAVA["CoacAI"], JAVA[opponent]]
    if seat:
        names.reverse()
    path = str(load_map(map_name).path)
    rows = harness.request("games", path, *names, games, limit)["results"]
    out = []
    for winner, cycles, crc, *times in rows:
        mx, total, cmx, ctotal = times[seat * 2 : seat * 2 + 2] + times[4 + seat * 2 : 6 + seat * 2]
        out.append(
            {
                "outcome": _outcome(winner, seat),
                "cycles": cycles,
                "crc": crc,
                "max_ms": mx / 1e6,
                "sum_ms": total / 1e6,
                "cpu_max_ms": cmx / 1e6,
                "cpu_sum_ms": ctotal / 1e6,
            }
        )
    return out


def _wdl(games: list[dict]) -> str:
    c = Counter(g["outcome"] for g in games)
    return f"{c['W']}/{c['D']}/{c['L']}"


def agreement(seeds: int, harness: Harness | None) -> tuple[list[dict], list[dict]]:
    """Print the table; return every game of ours and of Java's on the timed map."""
    print(
        f"{'map':24} {'opponent':14} {'seat':>4} {'ours W/D/L':>11} {'distinct':>8} {'drawing':>7} "
        f"{'Java W/D/L':>11} {'distinct':>8} {'shared':>6}"
    )
    timed_ours, timed_java = [], []
    total = Counter()
    all_ours, all_java = set(), set()
    for map_name, limit in MAPS:
        for opponent in OPPONENTS:
            for seat in (0, 1):
                ours = [play_ours(map_name, seat, opponent, s, limit) for s in range(seeds)]
                assert all(g["fault"] == "" for g in ours), [g["fault"] for g in ours]
                mine = {g["crc"] for g in ours}
                all_ours |= {(map_name, opponent, seat, c) for c in mine}
                total.update(g["outcome"] for g in ours)
                drawing = sum(1 for g in ours if g["draws"])
                cells = [_wdl(ours), len(mine), drawing]
                if harness is not None:
                    java = play_java(harness, map_name, seat, opponent, seeds, limit)
                    theirs = {g["crc"] for g in java}
                    all_java |= {(map_name, opponent, seat, c) for c in theirs}
                    total.update("j" + g["outcome"] for g in java)
                    shared = sum(1 for g in java if g["crc"] in mine)
                    total["shared"] += shared
                    if drawing == 0:  # ours is one game; Java, deterministic until a draw, must play it every time
                        total["steady"] += 1
                        total["steady_java"] += shared == len(java)
                    cells += [_wdl(java), len(theirs), shared]
                    if map_name == TIMED_MAP:
                        timed_java += java
                else:
                    cells += ["-", "-", "-"]
                if map_name == TIMED_MAP:
                    timed_ours += ours
                name = map_name.split("/")[-1]
                print(
                    f"{name:24} {opponent:14} {seat:>4} {cells[0]:>11} {cells[1]:>8} {cells[2]:>7} "
                    f"{cells[3]:>11} {cells[4]:>8} {cells[5]:>6}"
                )
    games = seeds * len(MAPS) * len(OPPONENTS) * 2
    print(
        f"total: {games} games each side; ours W/D/L {total['W']}/{total['D']}/{total['L']}, "
        f"{len(all_ours)} distinct games"
        + (
            f"; Java W/D/L {total['jW']}/{total['jD']}/{total['jL']}, {len(all_java)} distinct games, "
            f"{total['shared']} of Java's games identical to one of ours; pairings where ours never drew: "
            f"{total['steady']}, in {total['steady_java']} of them every Java game is that game"
            if harness is not None
            else ""
        )
    )
    return timed_ours, timed_java


def decision_times(ours: list[dict], java: list[dict]) -> None:
    n = sum(g["decisions"] for g in ours)
    mean = sum(g["mean_ms"] * g["decisions"] for g in ours) / n
    worst = max(g["max_ms"] for g in ours)
    cpu_mean = sum(g["cpu_sum_ms"] for g in ours) / n
    cpu_worst = max(g["cpu_max_ms"] for g in ours)
    print(
        f"ours: {len(ours)} games on {TIMED_MAP}, {n} decisions: wall clock mean {mean:.2f} ms, worst {worst:.1f} ms "
        f"({'within' if worst < 100 else 'OVER'} the 100 ms budget); CPU time mean {cpu_mean:.2f} ms, "
        f"worst {cpu_worst:.2f} ms"
    )
    if java:
        cycles = sum(g["cycles"] for g in java)
        print(
            f"Java: {len(java)} games, {cycles} decisions: wall clock mean {sum(g['sum_ms'] for g in java) / cycles:.3f} ms, "
            f"worst {max(g['max_ms'] for g in java):.1f} ms; CPU time mean "
            f"{sum(g['cpu_sum_ms'] for g in java) / cycles:.3f} ms, worst {max(g['cpu_max_ms'] for g in java):.2f} ms"
        )


def speed(rounds: int, games: int, warmup: int, with_java: bool) -> None:
    bench = None
    if with_java:
        from benchmarks import javaref

        bench = javaref.JavaSession()
    try:
        print(f"{'pairing':46} {'games':>5} {'ours c/s':>9} {'Java c/s':>9} {'ratio':>6}")
        for map_name, opponent, limit in SPEED:
            path = str(load_map(map_name).path)
            if bench:
                bench.request("games", path, JAVA["CoacAI"], JAVA[opponent], warmup, limit, 2, 1)
            ours_c = ours_t = java_c = java_t = 0.0
            for r in range(rounds):
                if bench:
                    j = bench.request("games", path, JAVA["CoacAI"], JAVA[opponent], games, limit, 2, 1)
                    java_c += j["cycles"]
                    java_t += j["cpu_ns"] / 1e9
                t0 = time.process_time()
                for g in range(games):
                    seed = 1000 + r * games + g
                    res = play_match(map_name, CoacAI(seed=seed), make_policy(opponent), max_cycles=limit, seed=seed)
                    ours_c += res.cycles
                ours_t += time.process_time() - t0
            ocps = ours_c / ours_t
            jcps = java_c / java_t if java_t else None
            label = f"CoacAI vs {opponent} on {map_name.split('/')[-1]}"
            print(
                f"{label:46} {rounds * games:>5} {ocps:>9,.0f} {f'{jcps:,.0f}' if jcps else '-':>9} "
                f"{f'{ocps / jcps:.3f}' if jcps else '-':>6}"
            )
    finally:
        if bench:
            bench.close()


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=3, help="games per pairing and seat on each side (default 3)")
    ap.add_argument("--java", action="store_true", help="play the jar's CoacAI beside ours")
    ap.add_argument("--speed-rounds", type=int, default=3, help="alternating speed rounds (default 3; 0: none)")
    ap.add_argument("--speed-games", type=int, default=3, help="games per side and speed round (default 3)")
    ap.add_argument("--warmup", type=int, default=20, help="Java games per speed pairing before timing (default 20)")
    args = ap.parse_args(argv)
    print(f"machine: {platform.machine()}, {os.cpu_count()} CPUs, Python {platform.python_version()}")
    harness = Harness("CoacGames") if args.java else None
    t0 = time.perf_counter()
    try:
        print("\n== agreement: CoacAI's wins/draws/losses against the classic bots ==")
        timed_ours, timed_java = agreement(args.seeds, harness)
        print("\n== decision time of CoacAI on the 16x16 map ==")
        decision_times(timed_ours, timed_java)
    finally:
        if harness is not None:
            harness.close()
    if args.speed_rounds > 0:
        print("\n== speed: game cycles per CPU second, ours and Java's in alternating rounds ==")
        speed(args.speed_rounds, args.speed_games, args.warmup, args.java)
    print(f"\n(run took {time.perf_counter() - t0:.0f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())

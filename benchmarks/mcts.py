"""Playouts per second of NaiveMCTS and MonteCarlo, ours beside microRTS's, on the same game state, in one run.

    python benchmarks/mcts.py [--iterations 100] [--calls 3] [--rounds 3] [--warmup 20]
                              [--algo NaiveMCTS MonteCarlo] [--timed 3] [--no-java]
                              [--games 0] [--java-games N] [--game-iterations 20]
                              [--opponents RandomBiased WorkerRush]
                              [--decisions 0] [--no-playouts] [--states MAP ...]

Each state is reached on both engines the same way: the map with unit IDs from
0, a deterministic bot (WorkerRush) for both players, until the first cycle at
or after the given one at which player 0 has an idle unit. The two states are
compared unit by unit and pending action by pending action (``same state``).

Then, in rounds alternating between Java (one warm JVM running
``benchmarks/java/SearchBench.java`` through ``benchmarks/javaref.py``, after
``--warmup`` decisions for its JIT) and us, each side makes ``--calls``
decisions for player 0 from that state with a fresh search of microRTS's
default parameters (look-ahead 100, depth 10, epsilons 0.3 / 0.0 / 0.4,
RandomBiased playouts, SimpleSqrtEvaluationFunction3) and an iteration budget
of ``--iterations`` playouts instead of a time budget. ``playouts/s`` is
playouts per CPU second: Java's main thread only (JIT and GC threads left out,
the favourable figure for Java), this whole process for us; ``ratio`` is
ours / Java; ``wall`` the same per wall-clock second. With ``--timed N`` each
side also makes N decisions with the default 100 ms time budget and the
playouts each fitted in are printed (MonteCarlo: ``max_actions`` 100 on both
sides, the parameter microRTS lists; its one-argument constructor keeps every
combination instead).

With ``--decisions N`` each side also makes N decisions of ``--iterations``
playouts on each state and compares the actions chosen, unit by unit: the
total variation distance between the two sides' empirical distributions of a
unit's action, averaged over the units, beside the same distance between the
two halves of each side's own decisions and between half samples of the two
sides (what sampling noise alone gives at half the sample size).

With ``--games N`` each side then plays N games of each search (player 0,
``--game-iterations`` playouts per decision, no time budget, so that machine
load cannot change the games) against each of ``--opponents`` (player 1) on
``--game-map``, to compare the strength of the two implementations: wins,
draws and losses, and how many distinct games they were (ours: distinct final
states of seeds 0..N-1; Java, unseeded: distinct (winner, length) pairs, a
lower bound). ``--java-games`` plays another number of games on the Java side
(its games are fast; ours are not).

Each decision draws its own random numbers (Java's generators are unseeded,
ours seeded per call), so the playouts are different games of the same kind
on the same state; they are timing samples, not distinct results.
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time
from pathlib import Path

if __package__ in (None, ""):
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from agents.search import MonteCarlo, NaiveMCTS
from beclone.engine.actions import ATTACK, PRODUCE
from beclone.engine.maps import load_map
from beclone.engine.serialize import state_json
from beclone.engine.view import View
from beclone.match import Match
from beclone.policy import make_policy
from benchmarks import javaref

ROOT = Path(__file__).resolve().parents[1]
MAPS = ROOT / "maps"
# map, cycle, bot that plays both sides up to it
STATES = [
    ("8x8/basesWorkers8x8.xml", 100, "WorkerRush"),
    ("16x16/basesWorkers16x16.xml", 200, "WorkerRush"),
    ("BWDistantResources32x32.xml", 400, "WorkerRush"),
]
JAVA_BOTS = {
    "WorkerRush": "ai.abstraction.WorkerRush",
    "LightRush": "ai.abstraction.LightRush",
    "RandomBiased": "ai.RandomBiasedAI",
    "Random": "ai.RandomAI",
}
SEARCHES = {"NaiveMCTS": NaiveMCTS, "MonteCarlo": MonteCarlo}


def reach(map_name: str, cycle: int, bot: str):
    """Our game at the first cycle >= ``cycle`` where player 0 has an idle unit, both sides played by ``bot``."""
    m = Match(load_map(map_name), (make_policy(bot), make_policy(bot)), max_cycles=10 * cycle + 1000)
    gs = m.gs
    while not (gs.time >= cycle and gs.idle_count(0)):
        if m.cycle_step():
            raise RuntimeError(f"{map_name}: the game ended at cycle {gs.time} before cycle {cycle}")
    return gs


def _action_key(type_: int, parameter: int, x: int, y: int, unit_type: str | None) -> tuple:
    if type_ == ATTACK:
        return (type_, x, y)
    return (type_, parameter, unit_type if type_ == PRODUCE else None)


def describe(gs) -> dict:
    """The state in the harness's terms, for comparing the two sides."""
    units = sorted([u.id, u.type.name, u.player, u.x, u.y, u.hp, u.resources] for u in gs.units)
    pending = sorted(
        [uid, *_action_key(a.action.type, a.action.parameter, a.action.x, a.action.y, a.action.unit_type), a.time]
        for uid, a in gs.pending.items()
    )
    return {"time": gs.time, "res": list(gs.res), "units": units, "pending": pending}


def describe_java(answer: dict) -> dict:
    pending = sorted([p[0], *_action_key(p[1], p[2], p[3], p[4], p[5]), p[6]] for p in answer["pending"])
    return {"time": answer["time"], "res": answer["res"], "units": sorted(answer["units"]), "pending": pending}


def ours(gs, algo: str, calls: int, iterations: int | None, seed0: int) -> dict:
    """``calls`` decisions of a fresh search for player 0 on ``gs``: playouts, CPU and wall nanoseconds."""
    playouts = cpu = wall = 0
    for i in range(calls):
        if iterations is None:
            search = SEARCHES[algo](seed=seed0 + i)
        else:
            search = SEARCHES[algo](time_budget=None, iterations=iterations, seed=seed0 + i)
        view = View(gs, 0)
        search.reset(0, view)
        c0, t0 = time.process_time_ns(), time.perf_counter_ns()
        search.act(view)
        cpu += time.process_time_ns() - c0
        wall += time.perf_counter_ns() - t0
        playouts += search.last.iterations
    return {"calls": calls, "playouts": playouts, "cpu_ns": cpu, "ns": wall}


def rate(r: dict, key: str) -> float:
    return r["playouts"] / (r[key] / 1e9) if r[key] else float("nan")


def tv(a: list, b: list) -> float:
    """Total variation distance between two samples' empirical distributions."""
    keys = set(a) | set(b)
    return 0.5 * sum(abs(a.count(k) / len(a) - b.count(k) / len(b)) for k in keys)


def unit_tv(a: list[dict], b: list[dict]) -> float:
    """The mean over units of the distance between the two samples of that unit's chosen action."""
    units = sorted(set().union(*a, *b))
    return sum(tv([d.get(u) for d in a], [d.get(u) for d in b]) for u in units) / len(units)


def decisions(java, gs, algo: str, args) -> None:
    """The unit actions each side chooses on ``gs`` (see the module docstring)."""
    mine = []
    for i in range(args.decisions):
        search = SEARCHES[algo](time_budget=None, iterations=args.iterations, seed=10_000 + i)
        view = View(gs, 0)
        search.reset(0, view)
        pa = search.act(view)
        mine.append({uid: _action_key(a.type, a.parameter, a.x, a.y, a.unit_type) for uid, a in pa})
    h = len(mine) // 2
    line = f"  {algo:<10} {args.decisions} decisions of {args.iterations} playouts, per unit: "
    if java is None:
        print(line + f"halves of ours apart by {unit_tv(mine[:h], mine[h:]):.3f}")
        return
    answer = java.request("choose", algo, args.iterations, args.decisions)
    theirs = [{u[0]: _action_key(u[1], u[2], u[3], u[4], u[5]) for u in pa} for pa in answer["actions"]]
    print(
        line + f"ours and Java apart by {unit_tv(mine, theirs):.3f}; sampling noise: halves of ours "
        f"{unit_tv(mine[:h], mine[h:]):.3f}, halves of Java {unit_tv(theirs[:h], theirs[h:]):.3f}, "
        f"ours vs Java at half the sample {unit_tv(mine[:h], theirs[h:]):.3f}",
        flush=True,
    )


def timing(java, gs, algo: str, args) -> None:
    """Playouts per second of both sides, rounds alternating (see the module docstring)."""
    if java is not None:
        java.request("search", algo, args.iterations, args.warmup)
    mine = {"playouts": 0, "cpu_ns": 0, "ns": 0}
    theirs = {"playouts": 0, "cpu_ns": 0, "ns": 0}
    for r in range(args.rounds):
        if java is not None:
            a = java.request("search", algo, args.iterations, args.calls)
            for k in theirs:
                theirs[k] += a[k]
        b = ours(gs, algo, args.calls, args.iterations, 1000 * r)
        for k in mine:
            mine[k] += b[k]
    line = (
        f"  {algo:<10} {args.iterations} playouts x {args.rounds * args.calls} decisions: "
        f"ours {rate(mine, 'cpu_ns'):8.1f} playouts/s (wall {rate(mine, 'ns'):8.1f})"
    )
    if java is not None:
        line += (
            f" | Java {rate(theirs, 'cpu_ns'):8.1f} playouts/s (wall {rate(theirs, 'ns'):8.1f})"
            f" | ratio {rate(mine, 'cpu_ns') / rate(theirs, 'cpu_ns'):.4f}"
            f" (wall {rate(mine, 'ns') / rate(theirs, 'ns'):.4f})"
        )
    print(line, flush=True)


def timed(java, gs, algo: str, args) -> None:
    """Playouts that fit in microRTS's default 100 ms decision, both sides."""
    b = ours(gs, algo, args.timed, None, 7)
    line = (
        f"  {algo:<10} 100 ms per decision x {args.timed}: ours {b['playouts'] / args.timed:.1f} "
        f"playouts/decision ({b['ns'] / args.timed / 1e6:.1f} ms wall)"
    )
    if java is not None:
        a = java.request("timed", algo, args.timed)
        line += f" | Java {a['playouts'] / args.timed:.1f} playouts/decision ({a['ns'] / args.timed / 1e6:.1f} ms wall)"
    print(line, flush=True)


def tally(results: list[tuple[int, int]]) -> str:
    wins = sum(1 for w, _ in results if w == 0)
    losses = sum(1 for w, _ in results if w == 1)
    return f"{wins} won, {len(results) - wins - losses} drawn, {losses} lost"


def strength(java, args) -> None:
    """Games of each search against each opponent on both sides (see the module docstring)."""
    print(
        f"\ngames on {args.game_map}, {args.game_iterations} playouts per decision, no time budget, "
        f"cycle limit {args.max_cycles}"
    )
    for algo in args.algo:
        for opp in args.opponents:
            results, finals = [], set()
            t0 = time.perf_counter()
            for seed in range(args.games):
                search = SEARCHES[algo](time_budget=None, iterations=args.game_iterations, seed=seed)
                m = Match(load_map(args.game_map), (search, make_policy(opp)), max_cycles=args.max_cycles, seed=seed)
                r = m.play()
                results.append((r.winner, r.cycles))
                finals.add(state_json(m.gs))
            line = f"  {algo:<10} vs {opp:<12} ours: " + (
                f"{tally(results)} ({len(finals)} distinct games, {time.perf_counter() - t0:.0f} s)" if results else "-"
            )
            if java is not None:
                t0 = time.perf_counter()
                a = java.request(
                    "games",
                    algo,
                    args.game_iterations,
                    JAVA_BOTS[opp],
                    MAPS / args.game_map,
                    args.java_games,
                    args.max_cycles,
                )
                jr = [tuple(x) for x in a["results"]]
                line += f" | Java: {tally(jr)} ({len(set(jr))}+ distinct, {time.perf_counter() - t0:.0f} s)"
            print(line, flush=True)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--iterations", type=int, default=100, help="playouts per decision (default 100)")
    ap.add_argument("--calls", type=int, default=3, help="decisions per side per round (default 3)")
    ap.add_argument("--rounds", type=int, default=3, help="alternating rounds (default 3; 0: no playout timing)")
    ap.add_argument("--warmup", type=int, default=20, help="Java decisions before timing, per state (default 20)")
    ap.add_argument("--algo", nargs="+", default=["NaiveMCTS", "MonteCarlo"], choices=sorted(SEARCHES))
    ap.add_argument("--timed", type=int, default=3, help="decisions with the 100 ms budget per side (0: none)")
    ap.add_argument("--no-java", action="store_true", help="our side only")
    ap.add_argument("--games", type=int, default=0, help="games per search and opponent per side (default 0)")
    ap.add_argument("--java-games", type=int, default=None, help="games on the Java side (default: --games)")
    ap.add_argument("--game-iterations", type=int, default=20, help="playouts per decision in the games")
    ap.add_argument("--opponents", nargs="+", default=["RandomBiased", "WorkerRush"], choices=sorted(JAVA_BOTS))
    ap.add_argument("--game-map", default="8x8/basesWorkers8x8.xml")
    ap.add_argument("--max-cycles", type=int, default=3000, help="cycle limit of the games (default 3000)")
    ap.add_argument("--no-playouts", action="store_true", help="skip the states (playouts and decisions)")
    ap.add_argument("--states", nargs="+", default=[m for m, _, _ in STATES], choices=[m for m, _, _ in STATES])
    ap.add_argument("--decisions", type=int, default=0, help="decisions per side and state compared (default 0)")
    args = ap.parse_args(argv)
    java = None
    if not args.no_java:
        reason = javaref.unavailable_reason()
        if reason:
            print(f"Java unavailable: {reason}", file=sys.stderr)
            return 2
        java = javaref.JavaSession(harness="SearchBench")  # see its header for the commands
    print(
        f"machine: {platform.machine()} {platform.system()}, {os.cpu_count()} CPUs, Python {platform.python_version()}"
    )
    print(f"load average at start: {' '.join(f'{x:.1f}' for x in os.getloadavg())}")
    try:
        for map_name, cycle, bot in [] if args.no_playouts else [st for st in STATES if st[0] in args.states]:
            gs = reach(map_name, cycle, bot)
            same = "-"
            if java is not None:
                answer = java.request("state", MAPS / map_name, cycle, JAVA_BOTS[bot])
                same = "yes" if describe_java(answer) == describe(gs) else "NO"
            idle = len(gs.idle_units(0))
            print(
                f"\nstate {map_name} cycle {gs.time} ({bot} both sides): {len(gs.units)} units, "
                f"{idle} idle for player 0; same state on both sides: {same}"
            )
            for algo in args.algo:
                if args.rounds:
                    timing(java, gs, algo, args)
                if args.timed:
                    timed(java, gs, algo, args)
                if args.decisions:
                    decisions(java, gs, algo, args)
        if args.java_games is None:
            args.java_games = args.games
        if args.games or (args.java_games and java is not None):
            strength(java, args)
    finally:
        if java is not None:
            java.close()
    print(f"\nload average at end: {' '.join(f'{x:.1f}' for x in os.getloadavg())}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

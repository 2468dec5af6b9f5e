"""Speed of scripted-bot games: cycles per second and games per second, and where the time goes.

    python3 benchmarks/bots.py [--seconds S] [--profile] [--no-skip]

For each pairing it plays whole games (cycle limit 3000, microRTS defaults)
until ``--seconds`` of CPU time have passed (at least one game) and prints game
cycles and games per second of this process's CPU time (on a busy shared
machine wall-clock rates mostly measure the other processes), plus the
wall-clock rate. By default the match loop fast-forwards over
cycles in which no unit of either player is idle (exact for these bots);
``--no-skip`` measures every cycle being simulated and every bot being asked.
``--profile`` adds the top functions by own time for each pairing (cProfile).

Reference figures (Java microRTS, one warm JVM, 2-core machine): WorkerRush
mirror 8x8 105k cycles/s, LightRush vs LightDefense 16x16 73k, WorkerRush
mirror 16x16 117k, WorkerDefense vs WorkerRush 8x8 217k.
"""

from __future__ import annotations

import argparse
import cProfile
import io
import pstats
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from beclone.match import play_match  # noqa: E402
from beclone.policy import make_policy  # noqa: E402

PAIRINGS = [
    ("8x8/basesWorkers8x8.xml", "WorkerRush", "WorkerRush", 105_000),
    ("16x16/basesWorkers16x16.xml", "LightRush", "LightDefense", 73_000),
    ("16x16/basesWorkers16x16.xml", "WorkerRush", "WorkerRush", 117_000),
    ("8x8/basesWorkers8x8.xml", "WorkerDefense", "WorkerRush", 217_000),
]


def _noop(gs) -> None:
    pass


def measure(map_name: str, a: str, b: str, seconds: float, skip: bool) -> tuple[int, int, float, float]:
    """(games, cycles, CPU seconds, wall seconds) of repeated games between fresh bots."""
    games = cycles = 0
    c0, w0 = time.process_time(), time.perf_counter()
    while True:
        r = play_match(map_name, make_policy(a), make_policy(b), on_cycle=None if skip else _noop)
        games += 1
        cycles += r.cycles
        cpu = time.process_time() - c0
        if cpu >= seconds:
            return games, cycles, cpu, time.perf_counter() - w0


def profile(map_name: str, a: str, b: str, top: int = 12) -> str:
    prof = cProfile.Profile()
    prof.enable()
    for _ in range(3):
        play_match(map_name, make_policy(a), make_policy(b))
    prof.disable()
    out = io.StringIO()
    pstats.Stats(prof, stream=out).sort_stats("tottime").print_stats(top)
    lines = [ln for ln in out.getvalue().splitlines() if ln.strip()]
    start = next(i for i, ln in enumerate(lines) if ln.lstrip().startswith("ncalls"))
    return "\n".join(lines[start:])


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=3.0, help="time per pairing (3)")
    ap.add_argument("--profile", action="store_true", help="print the top functions per pairing")
    ap.add_argument("--no-skip", action="store_true", help="simulate and ask the bots every cycle")
    args = ap.parse_args(argv)
    make_policy("WorkerRush")  # import the bots before timing
    head = f"{'pairing':50} {'games':>5} {'cycles/s':>9} {'games/s':>7} {'wall c/s':>9} {'Java':>8} {'ratio':>5}"
    print(head)
    for map_name, a, b, java in PAIRINGS:
        games, cycles, cpu, wall = measure(map_name, a, b, args.seconds, not args.no_skip)
        cps = cycles / cpu
        label = f"{a} vs {b} on {map_name.split('/')[-1]}"
        print(
            f"{label:50} {games:>5} {cps:>9,.0f} {games / cpu:>7.1f} {cycles / wall:>9,.0f} {java:>8,} {cps / java:>5.2f}"
        )
        if args.profile:
            print(profile(map_name, a, b))
            print()
    return 0


if __name__ == "__main__":
    sys.exit(main())

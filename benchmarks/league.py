"""The evaluation protocol of a league member against the scripted bots of its pool, timed.

    python3 benchmarks/league.py runs/league/8x8 [--member champion] [--games 20] [--workers 2]
                                 [--modes greedy,sampled] [--unseen-maps 8x8/basesWorkers8x8A.xml,...]

Plays ``beclone league evaluate`` (:mod:`beclone.league.evaluation`): ``--games``
games per bot, mode and map (seats swapped), greedy and sampled, on the maps the
league trained on and on maps it never saw, every game opened by the plan's
``evaluation.opening`` cycles of random play, into ``DIR/evaluation/<mode>/<member>/``
(a rerun plays only what is missing). Prints the protocol's table (per bot, mode
and maps: seat 0, seat 1 and both, each with W-D-L and the distinct games behind
it), the games and distinct games in all, and the time taken.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))


def main(argv: list[str] | None = None) -> int:
    from beclone.commands.league import add_protocol_arguments, evaluate
    from beclone.league.evaluation import protocol_lines
    from beclone.league.state import stored_plan
    from beclone.tournament.results import distinct

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("dir", help="league folder")
    add_protocol_arguments(ap)
    args = ap.parse_args(argv)
    from beclone.errors import BecloneError

    t0 = time.perf_counter()
    try:
        member, records = evaluate(args, progress=False)
    except BecloneError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    wall = time.perf_counter() - t0
    print("\n".join(protocol_lines(member, records, stored_plan(Path(args.dir)))))
    every = [r for recs in records.values() for r in recs]
    n, unknown = distinct(every)
    print(
        f"\n{len(every)} games, {n} distinct"
        + (f" + {unknown} without a digest" if unknown else "")
        + f", {wall:.0f} s"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())

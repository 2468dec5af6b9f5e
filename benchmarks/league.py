"""Win rates of a league member against each scripted bot of its pool, through the tournament runner.

    python3 benchmarks/league.py runs/league/8x8 [--member main-g3] [--games 100] [--workers 2]

Plays ``--games`` games (seats swapped: half from each seat) of the member
(default: the newest main snapshot) against every scripted member of the pool,
on the league's maps and rules, into ``DIR/benchmark/<greedy|sampled>/<member>/results.jsonl``
(a rerun plays only what is missing), then prints per bot the wins, draws,
losses, the win rate and the score (wins + half the draws), and the time taken.
"""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import replace
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))


def main(argv: list[str] | None = None) -> int:
    from beclone.league.pool import Pool
    from beclone.league.run import derive_seed, stored_plan
    from beclone.league.stages import LocalBackend
    from beclone.league.state import load_state
    from beclone.tournament.results import read_results

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("dir", help="league folder")
    ap.add_argument(
        "--member",
        default="",
        help="member to test (default: the newest main snapshot; 'champion': the one `league status` names)",
    )
    ap.add_argument("--games", type=int, default=100, help="games per bot, even (seats swapped)")
    ap.add_argument("--workers", type=int, default=2, help="game processes (0: this process)")
    ap.add_argument(
        "--greedy",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="the member plays its most likely action (default: the plan's evaluation.greedy)",
    )
    args = ap.parse_args(argv)
    folder = Path(args.dir)
    state = load_state(folder)
    plan = stored_plan(folder)
    pool = Pool.from_list(state.members)
    if args.member == "champion":
        from beclone.league.report import champion, member_rows

        best = champion(member_rows(folder)[0])
        member = best["name"] if best else "bc"
    else:
        member = args.member or (pool.latest("main").name if pool.latest("main") else "bc")
    bots = [m for m in pool.scripted()]
    greedy = plan.evaluation.greedy if args.greedy is None else args.greedy
    plan = replace(plan, evaluation=replace(plan.evaluation, games=args.games, workers=args.workers, greedy=greedy))
    t0 = time.perf_counter()
    out = folder / "benchmark" / ("greedy" if greedy else "sampled")
    LocalBackend(verbose=False).evaluate(
        plan,
        (member, pool[member].policy_spec(folder)),
        [(b.name, b.policy_spec(folder)) for b in bots],
        out,
        derive_seed(plan.league.seed, "benchmark", member),
    )
    wall = time.perf_counter() - t0
    records = read_results(out / member / "results.jsonl")
    print(
        f"{member} (step {pool[member].step}, {'greedy' if greedy else 'sampled'} actions) on "
        f"{', '.join(plan.league.maps)}, {args.games} games per bot, seats swapped"
    )
    print(f"{'bot':<16}{'W':>5}{'D':>5}{'L':>5}{'win %':>8}{'score %':>9}")
    for b in bots:
        w = d = n = 0
        for r in records:
            if {r["p0"], r["p1"]} != {member, b.name}:
                continue
            seat = 0 if r["p0"] == member else 1
            n += 1
            w += r["winner"] == seat
            d += r["winner"] == -1
        if n:
            print(f"{b.name:<16}{w:>5}{d:>5}{n - w - d:>5}{100 * w / n:>8.1f}{100 * (w + 0.5 * d) / n:>9.1f}")
    print(f"{len(records)} games, {wall:.0f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())

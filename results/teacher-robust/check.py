"""Which games a CompetitionExpert setting loses against the deterministic classic bots, from the exact starts.

    python results/teacher-robust/check.py SPEC [SPEC ...]

Each SPEC plays WorkerRush, LightRush, HeavyRush, RangedRush, WorkerDefense, LightDefense and Idle on the
three goal maps from both seats, one game each (game seed 0: these bots draw no random number, so one game
is the pair's only game), and prints the games it does not win.
"""

import sys

from beclone.match import play_match
from beclone.policy import make_policy

MAPS = (("8x8/basesWorkers8x8A.xml", 3000), ("8x8/FourBasesWorkers8x8.xml", 3000), ("NoWhereToRun9x8.xml", 4000))
BOTS = ("WorkerRush", "LightRush", "HeavyRush", "RangedRush", "WorkerDefense", "LightDefense", "Idle")


def main(argv: list[str]) -> int:
    for spec in argv:
        lost, games = [], 0
        for mp, cycles in MAPS:
            for bot in BOTS:
                for seat in (0, 1):
                    players = [make_policy(bot), make_policy(bot)]
                    players[seat] = make_policy(spec)
                    r = play_match(mp, players[0], players[1], max_cycles=cycles, seed=0)
                    games += 1
                    if r.winner != seat:
                        lost.append(f"{mp.rsplit('/', 1)[-1][:-4]} vs {bot} seat {seat} ({r.reason}, cycle {r.cycles})")
        print(f"{spec}: {games - len(lost)}/{games} won" + "".join(f"\n  lost: {x}" for x in lost))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

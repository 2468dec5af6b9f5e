"""Wins of the clone per gauntlet folder, in all and per opponent, with the count of distinct games.

    python results/clone-dart/opened.py GAUNTLET [GAUNTLET ...]

Each GAUNTLET is a folder with the ``results.jsonl`` of a gauntlet whose learned player is named ``Clone``
(counted by ``results/dagger-exact/pairs.py``, summed over the maps).
"""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "dagger-exact"))
from pairs import pairs  # noqa: E402


def main(argv: list[str]) -> int:
    for folder in argv:
        table, digests, _ = pairs(Path(folder))  # (opponent, map) -> [won, games], digests
        per: dict[str, list[int]] = {}
        for (opponent, _), (won, games) in table.items():
            w = per.setdefault(opponent, [0, 0])
            w[0] += won
            w[1] += games
        won = sum(w for w, _ in per.values())
        games = sum(n for _, n in per.values())
        distinct = len(set().union(*digests.values()))
        print(f"{folder}: {won}/{games} games won, {distinct} distinct")
        print("  " + ", ".join(f"{o} {a}/{n}" for o, (a, n) in sorted(per.items())))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

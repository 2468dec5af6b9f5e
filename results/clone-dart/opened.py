"""Wins of the clone per gauntlet folder, in all and per opponent, with the count of distinct games.

    python results/clone-dart/opened.py GAUNTLET [GAUNTLET ...]

Each GAUNTLET is a folder with the ``results.jsonl`` of a gauntlet whose learned player is named ``Clone``.
"""

import json
import sys
from pathlib import Path


def main(argv: list[str]) -> int:
    for folder in argv:
        rows = [json.loads(line) for line in Path(folder, "results.jsonl").read_text().splitlines() if line.strip()]
        per: dict[str, list[int]] = {}
        won = 0
        for r in rows:
            seat = 0 if r["p0"] == "Clone" else 1
            w = per.setdefault(r["p1"] if seat == 0 else r["p0"], [0, 0])
            w[0] += int(r["winner"] == seat)
            w[1] += 1
            won += int(r["winner"] == seat)
        distinct = len({r["digest"] for r in rows})
        print(f"{folder}: {won}/{len(rows)} games won, {distinct} distinct")
        print("  " + ", ".join(f"{o} {a}/{n}" for o, (a, n) in sorted(per.items())))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

"""Games played and won (so kept) per opponent, map and seat, from the manifests of won-games datasets.

    python results/self-imitation/kept.py MANIFEST.json [MANIFEST.json ...]

Each manifest is a dataset of ``beclone demos --keep-games won`` (one board size); its ``expert_scores``
count every game played and the games kept. Prints one line per opponent, and per map the games won of
those played from each seat, then the totals and the samples kept.
"""

import json
import sys
from pathlib import Path


def rows(paths: list[str]) -> tuple[dict, int]:
    out: dict[tuple[str, str, int], list[int]] = {}
    samples = 0
    for p in paths:
        m = json.loads(Path(p).read_text())
        samples += m["samples"]
        seats = m["seats"]
        for key, s in m["expert_scores"].items():
            parts = key.split("|")
            opp = next((x[3:] for x in parts if x.startswith("vs ")), m["opponents"][0])
            seat = next((int(x[5:]) for x in parts if x.startswith("seat ")), seats[0])
            cell = out.setdefault((opp, Path(parts[0]).stem, seat), [0, 0])
            cell[0] += s["games_kept"]
            cell[1] += s["games"]
    return out, samples


def main() -> None:
    table, samples = rows(sys.argv[1:])
    maps = sorted({m for _, m, _ in table})
    print("won (kept) of played, seat 0 / seat 1")
    print(f"{'opponent':14}" + "".join(f"{m:>26}" for m in maps))
    for opp in sorted({o for o, _, _ in table}):
        cells = []
        for m in maps:
            a = table.get((opp, m, 0), [0, 0])
            b = table.get((opp, m, 1), [0, 0])
            cells.append(f"{a[0]}/{a[1]} / {b[0]}/{b[1]}")
        print(f"{opp:14}" + "".join(f"{c:>26}" for c in cells))
    kept = sum(v[0] for v in table.values())
    played = sum(v[1] for v in table.values())
    print(f"all: {kept} of {played} games won and kept, {samples} samples")


if __name__ == "__main__":
    main()

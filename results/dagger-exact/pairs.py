"""Per opponent and map, the clone's wins in gauntlet folders, and the pairs it wins in at least 90%.

    python results/dagger-exact/pairs.py DIR [DIR ...]

Each DIR holds a gauntlet's results.jsonl (the clone is the participant named Clone). A game counts for
the clone from whichever seat it played; a pair is an opponent on one map, over both seats. The
decision times are the machine's of the day (it may have been shared).
"""

import json
import sys
from pathlib import Path

GAUNTLET = "Clone"


def pairs(
    folder: Path, gauntlet: str = GAUNTLET
) -> tuple[dict[tuple[str, str], list[int]], dict[tuple[str, str], set[str]], float]:
    """Wins and games per (opponent, map), their distinct games' digests, and the mean decision time in ms
    over its decisions, of the participant ``gauntlet`` (the clone) playing every game of the folder."""
    out: dict[tuple[str, str], list[int]] = {}
    digests: dict[tuple[str, str], set[str]] = {}
    ms, decisions = 0.0, 0
    for line in (folder / "results.jsonl").read_text().splitlines():
        if not line.strip():
            continue
        r = json.loads(line)
        seat = 0 if r["p0"] == gauntlet else 1
        opp = r["p1"] if seat == 0 else r["p0"]
        key = (opp, Path(r["map"]).stem)
        won = out.setdefault(key, [0, 0])
        won[0] += int(r["winner"] == seat)
        won[1] += 1
        digests.setdefault(key, set()).add(r["digest"])
        me = r["players"][seat]
        ms += me["mean_decision_ms"] * me["decisions"]
        decisions += me["decisions"]
    return out, digests, ms / max(decisions, 1)


def main(argv: list[str]) -> int:
    found = {Path(d).name: pairs(Path(d)) for d in argv}
    tables = {name: t for name, (t, _, _) in found.items()}
    keys = sorted({k for t in tables.values() for k in t})
    maps = sorted({m for _, m in keys})
    for name, t in tables.items():
        print(f"{name}: wins per opponent and map (distinct games in parentheses)")
        print(f"{'opponent':<14}" + "".join(f"{m:>22}" for m in maps))
        for o in sorted({o for o, _ in t}):
            cells = [(t.get((o, m)), len(found[name][1].get((o, m), ()))) for m in maps]
            print(f"{o:<14}" + "".join(f"{'-' if c is None else f'{c[0]}/{c[1]} ({k})':>22}" for c, k in cells))
        per_map = [f"{m} {sum(t[k][0] for k in t if k[1] == m)}/{sum(t[k][1] for k in t if k[1] == m)}" for m in maps]
        print("per map: " + ", ".join(per_map))
        good = sum(1 for w, n in t.values() if w >= 0.9 * n)
        worst = min(w / n for w, n in t.values())
        total = sum(w for w, _ in t.values()), sum(n for _, n in t.values())
        print(
            f"pairs won in at least 90% of their games: {good} of {len(t)}; lowest: {worst:.0%}; "
            f"all: {total[0]}/{total[1]}; the clone's mean decision: {found[name][2]:.1f} ms\n"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

"""Side by side, the gauntlets of clones in results/bc-clone-gap/: wins per map and per opponent.

    python results/bc-clone-gap/summarize.py DIR [DIR ...]

Each DIR is a tournament folder of one gauntlet-*.toml (its results.jsonl). Per folder: the clone's
wins of all games on each map and overall, the distinct games (by digest), and per opponent its wins
over the three maps. A game counts for the clone from whichever seat it played.
"""

import json
import sys
from pathlib import Path

GAUNTLET = "Clone"
rows = []
for d in sys.argv[1:]:
    recs = [json.loads(x) for x in (Path(d) / "results.jsonl").read_text().splitlines() if x.strip()]
    won: dict[str, list[int]] = {}
    by_opp: dict[str, list[int]] = {}
    for r in recs:
        seat = 0 if r["p0"] == GAUNTLET else 1
        opp = r["p1"] if seat == 0 else r["p0"]
        w = int(r["winner"] == seat)
        won.setdefault(r["map"], [0, 0])
        won[r["map"]][0] += w
        won[r["map"]][1] += 1
        by_opp.setdefault(opp, [0, 0])
        by_opp[opp][0] += w
        by_opp[opp][1] += 1
    distinct = len({r["digest"] for r in recs})
    rows.append((Path(d).name, won, by_opp, len(recs), distinct))

maps = sorted({m for _, won, _, _, _ in rows for m in won})
opps = sorted({o for _, _, by, _, _ in rows for o in by})
print("wins of the clone (its likeliest actions; sampled ones where the folder ends in -sampled), per map and overall")
print(f"{'gauntlet':<22}" + "".join(f"{m:>22}" for m in maps) + f"{'all':>10}{'games':>7}{'distinct':>9}")
for name, won, _, n, distinct in rows:
    cells = "".join(f"{f'{won[m][0]}/{won[m][1]}':>22}" if m in won else f"{'-':>22}" for m in maps)
    total = sum(v[0] for v in won.values())
    print(f"{name:<22}{cells}{f'{total}/{n}':>10}{n:>7}{distinct:>9}")
print()
print("wins per opponent over the maps")
print(f"{'gauntlet':<22}" + "".join(f"{o[:12]:>13}" for o in opps))
for name, _, by, _, _ in rows:
    print(f"{name:<22}" + "".join(f"{f'{by[o][0]}/{by[o][1]}':>13}" if o in by else f"{'-':>13}" for o in opps))

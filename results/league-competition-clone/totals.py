"""Games won per mode and map group in packaged agents' evaluations (``benchmarks/agent.py``'s tables).

    python results/league-competition-clone/totals.py EVALUATION.txt [EVALUATION.txt ...]

Sums the ``both`` rows (both seats) of each mode's tables, the maps it trained on apart from those it
never saw, and prints the wins, the games and the win rate, and the pairs of bot and map won in at
least 90% of their games as the file says.
"""

import sys
from pathlib import Path


def totals(path: Path) -> list[str]:
    out, mode, group, sums = [], "", "", {}
    pairs: dict[tuple[str, str], str] = {}
    for line in path.read_text().splitlines():
        if line.startswith("## "):
            mode = line[3:].split(":")[0]
        elif line.startswith("### "):
            group = "never trained on" if "never trained on" in line else "trained on"
        parts = line.split()
        if len(parts) >= 9 and parts[1] == "both" and parts[2].isdigit():
            s = sums.setdefault((mode, group), [0, 0])
            s[0] += int(parts[3])
            s[1] += int(parts[2])
        if "pairs of bot and map won in at least 90% of their games:" in line:
            pairs[(mode, group)] = line.rsplit(":", 1)[1].strip()
    for (mode, group), (won, games) in sums.items():
        rate = 100 * won / games
        out.append(
            f"  {mode:<8} maps it {group:<17} {won:>4} of {games:>4} won ({rate:.1f}%), pairs at 90%: {pairs.get((mode, group), '?')}"
        )
    return out


if __name__ == "__main__":
    for arg in sys.argv[1:]:
        print(arg)
        print("\n".join(totals(Path(arg))))

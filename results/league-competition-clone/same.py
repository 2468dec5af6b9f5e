"""Whether two runs of one league plan did the same work: demonstrations, network and gauntlet games.

    python results/league-competition-clone/same.py DIR_A DIR_B

Compares, between the two league folders: the demonstrations' shards per board size (their SHA-256 in
the manifests), the BC network's weights (every tensor of ``bc/final.pt``, bit for bit), and the BC
member's gauntlet games (each game's digest and winner, matched by players, map and seed). Prints one
line per part and exits 1 when any differs.
"""

import json
import sys
from pathlib import Path


def shards(folder: Path) -> dict[str, list[str]]:
    out = {}
    for m in sorted(folder.glob("demos/*/manifest.json")):
        out[m.parent.name] = [s["sha256"] for s in json.loads(m.read_text())["shards"]]
    return out


def weights(folder: Path) -> dict:
    import torch

    return torch.load(folder / "bc" / "final.pt", map_location="cpu", weights_only=True)["state_dict"]


def games(folder: Path) -> dict[tuple, tuple]:
    out = {}
    for line in (folder / "games" / "bc" / "results.jsonl").read_text().splitlines():
        if line.strip():
            r = json.loads(line)
            out[(r["p0"], r["p1"], r["map"], r["seed"])] = (r["digest"], r["winner"])
    return out


def main(a: Path, b: Path) -> int:
    import torch

    same = True
    sa, sb = shards(a), shards(b)
    ok = sa == sb and bool(sa)
    print(f"demonstrations: {'the same' if ok else 'different'} ({sum(map(len, sa.values()))} shards)")
    same &= ok
    wa, wb = weights(a), weights(b)
    ok = wa.keys() == wb.keys() and all(torch.equal(wa[k], wb[k]) for k in wa)
    print(f"BC weights: {'the same' if ok else 'different'} ({len(wa)} tensors)")
    same &= ok
    ga, gb = games(a), games(b)
    ok = ga == gb and bool(ga)
    print(f"gauntlet games: {'the same' if ok else 'different'} ({len(ga)} games, {len(gb)} in the second)")
    same &= ok
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main(Path(sys.argv[1]), Path(sys.argv[2])))

"""Whether the league of tournaments/league-competition-dart.toml did the work of results/clone-dart/.

    python results/league-competition-dart/same.py WORK

Compares the league's four datasets (WORK/demos, WORK/demos-1 to -3) with the manifests of
results/clone-dart/data/ (each shard's SHA-256, per board size), and each BC member ``bc-s<k>`` (every
tensor of WORK/bc-s<k>/final.pt, bit for bit) with results/clone-dart/dart-s<k>.pt. Prints one line per
part and exits 1 when any differs.
"""

import json
import sys
from pathlib import Path

CLONE_DART = Path("results/clone-dart")
# the league's dataset folder -> the name of the same set in results/clone-dart/data/
DATASETS = {"demos": "demos-money", "demos-1": "demos-winners", "demos-2": "dart-money", "demos-3": "dart-winners"}


def shard_digests(manifest: Path) -> list[str]:
    return [s["sha256"] for s in json.loads(manifest.read_text())["shards"]]


def main(work: Path) -> int:
    import torch

    same = True
    for folder, name in DATASETS.items():
        for board in ("8x8", "9x8"):
            a = shard_digests(work / folder / board / "manifest.json")
            b = shard_digests(CLONE_DART / "data" / f"{name}-{board}.json")
            ok = a == b
            print(f"{folder}/{board} and {name}-{board}: {'the same' if ok else 'different'} shards ({len(a)})")
            same &= ok
    for k in (0, 1, 2):
        wa = torch.load(work / f"bc-s{k}" / "final.pt", map_location="cpu", weights_only=True)["state_dict"]
        wb = torch.load(CLONE_DART / f"dart-s{k}.pt", map_location="cpu", weights_only=True)["state_dict"]
        ok = wa.keys() == wb.keys() and all(torch.equal(wa[t], wb[t]) for t in wa)
        print(f"bc-s{k} and dart-s{k}: {'the same' if ok else 'different'} weights ({len(wa)} tensors)")
        same &= ok
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main(Path(sys.argv[1])))

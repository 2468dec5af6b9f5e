"""Observations a dataset labels two ways: the same planes and masks, another teacher's action.

    python results/clone-seats/ambiguity.py DATASET_FOLDER [DATASET_FOLDER ...]

All folders are read as one dataset (the `8x8` and `9x8` subfolders of a multi-size dataset apart). For
every distinct observation (its planes and its action masks), the distinct labels recorded with it. Prints per board size the samples, the
distinct observations, those recorded with more than one label (and the samples they hold), and how many
of those were recorded from both seats. No network can give each of those samples its label.
"""

import hashlib
import sys
from collections import defaultdict
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from fit import games_of  # noqa: E402


def main(argv: list[str]) -> int:
    boards: dict[str, dict[bytes, dict[bytes, set[int]]]] = defaultdict(lambda: defaultdict(lambda: defaultdict(set)))
    counts: dict[str, dict[bytes, int]] = defaultdict(lambda: defaultdict(int))
    for folder in map(Path, argv):
        for shard in sorted(folder.glob("shard-*.npz")) or sorted(folder.glob("*/shard-*.npz")):
            seat = [me for _, _, me, _ in games_of(shard.parent)]
            z = np.load(shard)
            obs, masks, labels, game = z["obs"], z["masks"], z["actions"], z["game"]
            board = f"{obs.shape[2]}x{obs.shape[1]}"
            for i in range(len(obs)):
                key = hashlib.blake2b(obs[i].tobytes() + masks[i].tobytes(), digest_size=16).digest()
                boards[board][key][labels[i].tobytes()].add(seat[int(game[i])])
                counts[board][key] += 1
    for board in sorted(boards):
        seen = boards[board]
        torn = [k for k, v in seen.items() if len(v) > 1]
        both = [k for k in torn if len(set().union(*seen[k].values())) > 1]
        samples = sum(counts[board].values())
        print(
            f"{board}: {samples} samples, {len(seen)} distinct observations; {len(torn)} observations "
            f"({sum(counts[board][k] for k in torn)} samples) carry more than one label, "
            f"{len(both)} of them recorded from both seats"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

"""How closely a clone fits its teacher's recorded games, game by game.

    python results/clone-seats/fit.py CHECKPOINT DATASET_FOLDER [DATASET_FOLDER ...]

For every recorded cycle, each cell of an own unit with a choice (more than one action type allowed):
the clone's likeliest action under the recorded masks against the teacher's label. A cell agrees when
the action type and the parameters that type uses agree. Prints per dataset folder the cells that agree,
the games (a seat of a recorded game) whose every cell agrees, the quartiles of the cycle of each game's
first disagreement, and that first disagreement of every game that has one. GridNet datasets only (the `8x8` and `9x8` subfolders of a
multi-size dataset are read alike).
"""

import json
import sys
from pathlib import Path

import numpy as np
import torch

from beclone.learn.checkpoint import load_model
from beclone.learn.model import MaskedCategorical

TYPES = ("none", "move", "harvest", "return", "produce", "attack")
# the GridNet cell's components each action type reads: 1 move, 2 harvest, 3 return, 4-5 produce, 6 attack
USED = {0: [0], 1: [0, 1], 2: [0, 2], 3: [0, 3], 4: [0, 4, 5], 5: [0, 6]}


def games_of(folder: Path) -> list[tuple[str, str, int, int]]:
    """The games of a dataset folder in their recording order: map, opponent, seat, seed."""
    m = json.loads((folder / "manifest.json").read_text())
    first, count = m["seeds"]["first"], m["seeds"]["count"]
    return [
        (Path(mp).stem, o, me, first + g)
        for mp in m["maps"]
        for _ in m["experts"]
        for o in m["opponents"]
        for me in m["seats"]
        for g in range(count)
    ]


def fit(model: torch.nn.Module, folder: Path) -> None:
    shards = sorted(folder.glob("shard-*.npz")) or sorted(folder.glob("*/shard-*.npz"))
    cells_ok = cells_all = 0
    bad_games: dict[tuple[str, int], tuple[int, str]] = {}
    games: set[tuple[str, int]] = set()
    for shard in shards:
        z = np.load(shard)
        obs, masks, labels, times, game = z["obs"], z["masks"], z["actions"], z["time"], z["game"]
        cells = obs.shape[1] * obs.shape[2]
        block = labels.shape[1] // cells
        nvec = tuple(model.cell_block()) * cells
        mode = np.empty_like(labels)
        with torch.no_grad():
            for s in range(0, len(obs), 2048):
                dist = MaskedCategorical(
                    model.logits(torch.from_numpy(obs[s : s + 2048].astype(np.float32))),
                    nvec,
                    torch.from_numpy(masks[s : s + 2048]),
                )
                mode[s : s + 2048] = dist.mode().numpy()
        labels = labels.reshape(len(obs), cells, block)
        mode = mode.reshape(len(obs), cells, block)
        choice = masks.reshape(len(obs), cells, -1)[:, :, : len(TYPES)].sum(axis=2) > 1
        label = [f"{mp} vs {o} seat {me} seed {seed}" for mp, o, me, seed in games_of(shard.parent)]
        for i in range(len(obs)):
            key = (label[int(game[i])], int(game[i]))
            games.add(key)
            for c in np.flatnonzero(choice[i]):
                want = int(labels[i, c, 0])
                used = USED[want]
                ok = bool((labels[i, c, used] == mode[i, c, used]).all())
                cells_all += 1
                cells_ok += ok
                if not ok and (key not in bad_games or bad_games[key][0] > int(times[i])):
                    x, y = c % obs.shape[2], c // obs.shape[2]
                    bad_games[key] = (
                        int(times[i]),
                        f"cell ({x},{y}) teacher {TYPES[want]} {labels[i, c].tolist()} "
                        f"clone {TYPES[int(mode[i, c, 0])]} {mode[i, c].tolist()}",
                    )
    print(
        f"{folder}: {cells_ok}/{cells_all} cells agree; {len(games) - len(bad_games)} of {len(games)} games agree on every cell"
    )
    if bad_games:
        first = np.array(sorted(t for t, _ in bad_games.values()))
        q1, med, q3 = (int(np.percentile(first, q, method="lower")) for q in (25, 50, 75))
        print(
            f"  the first disagreement of a game: cycle {first[0]} at the earliest, {q1} / {med} / {q3} (quartiles), {first[-1]} at the latest"
        )
    for key, (t, what) in sorted(bad_games.items()):
        print(f"  {key[0]}: first at cycle {t:>4}: {what}")


def main(argv: list[str]) -> int:
    model, _ = load_model(argv[0])
    model.eval()
    for folder in argv[1:]:
        fit(model, Path(folder))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

"""Where a clone leaves its teacher's choices in a game it drove (a dataset of `beclone demos --driver`).

    python results/clone-fit-exact/diverge.py CHECKPOINT DATASET_FOLDER [LIMIT]

For every recorded cycle, each cell of an own idle unit: the teacher's label against the clone's likeliest
action under the recorded masks. Prints the cycles where the action type differs (the first LIMIT,
default 15) and per action type of the teacher how often the clone agreed. GridNet datasets only.
"""

import sys
from pathlib import Path

import numpy as np
import torch

from beclone.learn.checkpoint import load_model
from beclone.learn.model import MaskedCategorical

TYPES = ("none", "move", "harvest", "return", "produce", "attack")


def main(argv: list[str]) -> int:
    model, _ = load_model(argv[0])
    model.eval()
    limit = int(argv[2]) if len(argv) > 2 else 15
    shards = sorted(Path(argv[1]).glob("shard-*.npz"))
    agree = np.zeros((len(TYPES), 2), dtype=int)
    shown = 0
    for shard in shards:
        z = np.load(shard)
        obs, masks, labels, times = z["obs"], z["masks"], z["actions"], z["time"]
        cells = obs.shape[1] * obs.shape[2]
        block = labels.shape[1] // cells
        nvec = tuple(model.cell_block()) * cells
        with torch.no_grad():
            dist = MaskedCategorical(
                model.logits(torch.from_numpy(obs.astype(np.float32))), nvec, torch.from_numpy(masks)
            )
            mode = dist.mode().numpy().reshape(len(obs), cells, block)
        labels = labels.reshape(len(obs), cells, block)
        type_masks = masks.reshape(len(obs), cells, -1)[:, :, : len(TYPES)]
        for i in range(len(obs)):
            for c in np.flatnonzero(type_masks[i].sum(axis=1) > 1):
                want, got = int(labels[i, c, 0]), int(mode[i, c, 0])
                agree[want, 0] += int(want == got)
                agree[want, 1] += 1
                if want != got and shown < limit:
                    shown += 1
                    x, y = c % obs.shape[2], c // obs.shape[2]
                    print(
                        f"cycle {int(times[i]):>5}  cell ({x},{y})  teacher {TYPES[want]:<8} "
                        f"{labels[i, c].tolist()}  clone {TYPES[got]:<8} {mode[i, c].tolist()}"
                    )
    print("teacher's type: clone agrees / cells")
    for t, (a, n) in zip(TYPES, agree):
        if n:
            print(f"  {t:<8} {a}/{n}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

"""What a GridNet clone predicts where its teacher acted: the confusion of the action types.

    python results/bc-clone-gap/confusion.py CHECKPOINT DATASET_SHARD [N]

Takes N samples (default 4000, drawn with seed 0) of one shard of a demonstration dataset
(``beclone demos``, e.g. ``DIR/9x8/shard-00001.npz``), and for every cell holding one of the teacher's
idle units compares the teacher's action type with the one the network finds likeliest (masked, as
a greedy player plays). Rows are the teacher's types, columns the clone's, then per type the share
predicted right. The last line gives, for the teacher's produce orders, the unit types it produced
and those the clone produced on the same cells where it did produce.
"""

import sys

import numpy as np
import torch

from beclone.learn.checkpoint import load_model
from beclone.learn.model import MaskedCategorical

TYPES = ["none", "move", "harvest", "return", "produce", "attack"]
UNITS = ["Resource", "Base", "Barracks", "Worker", "Light", "Heavy", "Ranged"]

model, _ = load_model(sys.argv[1])
model.eval()
z = np.load(sys.argv[2])
n = min(int(sys.argv[3]) if len(sys.argv) > 3 else 4000, len(z["obs"]))
idx = np.sort(np.random.default_rng(0).choice(len(z["obs"]), n, replace=False))
obs = torch.from_numpy(z["obs"][idx].astype(np.float32))
masks = torch.from_numpy(z["masks"][idx])
h, w = obs.shape[1:3]
with torch.no_grad():
    pred = MaskedCategorical(model.logits(obs), model.cell_block() * (h * w), masks).mode().numpy()
live = masks.numpy().reshape(n, h * w, 78).any(axis=2)
teacher = z["actions"][idx].reshape(n, h * w, 7)
clone = pred.reshape(n, h * w, 7)
print(f"{sys.argv[1]} on {n} samples of {sys.argv[2]}: teacher's type (rows) against the clone's (columns)")
print(f"{'':>9}" + "".join(f"{t:>9}" for t in TYPES) + f"{'right':>8}")
for t in range(len(TYPES)):
    sel = live & (teacher[:, :, 0] == t)
    row = [int((sel & (clone[:, :, 0] == q)).sum()) for q in range(len(TYPES))]
    share = f"{row[t] / sum(row):.2f}" if sum(row) else "-"
    print(f"{TYPES[t]:>9}" + "".join(f"{v:>9}" for v in row) + f"{share:>8}")
sel = live & (teacher[:, :, 0] == 4)
both = sel & (clone[:, :, 0] == 4)
made = np.bincount(teacher[:, :, 5][sel], minlength=len(UNITS))
got = np.bincount(clone[:, :, 5][both], minlength=len(UNITS))
print(
    "teacher's produce orders by unit type: " + ", ".join(f"{UNITS[i]} {made[i]}" for i in range(len(UNITS)) if made[i])
)
print(
    "the clone's, on those cells:           " + ", ".join(f"{UNITS[i]} {got[i]}" for i in range(len(UNITS)) if made[i])
)

"""Several checkpoints of one representation as one policy: their logits averaged, cell by cell.

    results/ensemble/ensemble.py:Ensemble  with  kwargs = { paths = ["a.pt", "b.pt"], greedy = true }

The mean of the networks' logits is, for each action component, the normalised geometric mean of
their distributions. The first checkpoint's representation is used; every other must have the same.
"""

from __future__ import annotations

import torch

from beclone.learn.checkpoint import CheckpointError, load_model
from beclone.learn.policy import CheckpointPolicy
from beclone.policy import PolicyError


class Ensemble(CheckpointPolicy):
    """The mean logits of the checkpoints in ``paths``."""

    def __init__(self, paths: list[str], greedy: bool = False, seed: int | None = None):
        if not paths:
            raise PolicyError("Ensemble: paths is empty, expected one checkpoint or more")
        super().__init__(paths[0], greedy=greedy, seed=seed)
        self.models = [self.model]
        for p in paths[1:]:
            try:
                model, payload = load_model(p)
            except CheckpointError as e:
                raise PolicyError(str(e)) from None
            if payload["representation"] != self.rep_desc:
                raise PolicyError(f"Ensemble: {p} has another representation than {paths[0]}")
            model.eval()
            self.models.append(model)
        self.name = "Ensemble(" + ",".join(paths) + ")"

    def logits(self, obs: torch.Tensor) -> torch.Tensor:
        return torch.stack([m.logits(obs) for m in self.models]).mean(0)

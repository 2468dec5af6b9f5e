"""Several checkpoints as one policy: their logits averaged, cell by cell.

    results/ensemble/ensemble.py:Ensemble  with  kwargs = { paths = ["a.pt", "b.pt"], greedy = true }

The mean of the networks' logits is, for each action component, the normalised geometric mean of
their distributions. ``weights`` (one positive number per checkpoint, equal by default) makes it a
weighted mean. The members must read their actions the same way (one representation name, the
same actions per cell and the same board in their checkpoints); their observation options may differ (for
example one with the seat plane of GridNet and one without): each member then reads the observation
of its own representation, and the first member's representation decodes the action.
"""

from __future__ import annotations

import numpy as np
import torch

from beclone.engine.game import GameState
from beclone.engine.view import View
from beclone.learn.policy import CheckpointPolicy
from beclone.policy import PolicyError


def _action_layout(desc: dict) -> tuple:
    return desc["name"], tuple(desc.get("cell_nvec") or ()), desc.get("width"), desc.get("height")


class Ensemble(CheckpointPolicy):
    """The mean logits of the checkpoints in ``paths``."""

    def __init__(
        self, paths: list[str], greedy: bool = False, seed: int | None = None, weights: list[float] | None = None
    ):
        if not paths:
            raise PolicyError("Ensemble: paths is empty, expected one checkpoint or more")
        if weights is not None and (len(weights) != len(paths) or any(not float(w) > 0 for w in weights)):
            raise PolicyError(f"Ensemble: weights {weights} expected one positive number per path ({len(paths)})")
        # None: the plain mean (the committed ensembles' games are played with it)
        self.weights = None if weights is None else torch.tensor([float(w) for w in weights]) / sum(map(float, weights))
        super().__init__(paths[0], greedy=greedy, seed=seed)
        self.members = [self]
        for p in paths[1:]:
            member = CheckpointPolicy(p, greedy=greedy)
            if _action_layout(member.rep_desc) != _action_layout(self.rep_desc):
                raise PolicyError(f"Ensemble: {p} reads its actions unlike {paths[0]} (representation or cells)")
            if member.unit_masks != self.unit_masks:
                raise PolicyError(f"Ensemble: {p} and {paths[0]} differ in unit masks")
            self.members.append(member)
        self.models = [m.model for m in self.members]
        self.same_view = all(m.rep_desc == self.rep_desc for m in self.members)
        self.name = "Ensemble(" + ",".join(paths) + ")"

    def reset(self, player: int, view: View) -> None:
        super().reset(player, view)
        for m in self.members[1:]:
            m.reset(player, view)

    def _mean(self, parts: list[torch.Tensor]) -> torch.Tensor:
        stacked = torch.stack(parts)
        if self.weights is None:
            return stacked.mean(0)
        return (stacked * self.weights.view(-1, *([1] * (stacked.dim() - 1)))).sum(0)

    def logits(self, obs: torch.Tensor) -> torch.Tensor:
        return self._mean([m.logits(obs) for m in self.models])

    def game_logits(self, gs: GameState, player: int) -> torch.Tensor:
        if self.same_view:
            return super().game_logits(gs, player)
        # each member reads the observation of its own representation
        obs = [torch.from_numpy(np.ascontiguousarray(m._rep.observe(gs, player))[None]) for m in self.members]
        with torch.no_grad():
            return self._mean([m.model.logits(o) for m, o in zip(self.members, obs)])

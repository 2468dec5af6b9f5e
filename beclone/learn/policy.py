"""A trained checkpoint as a policy: ``checkpoint:PATH`` in any bot spec.

Each cycle in which the player has an idle unit, the network reads the
observation of its representation (rebuilt from the description stored in the
checkpoint), samples an action vector (masked by default, or the most likely
one with ``greedy=True``) and the representation decodes it into commands: one
command per cycle with the global representation, one per cell with GridNet.
A network of the fully convolutional encoder (``fcn``) plays maps of any size;
the others play the board size they were trained on.

    beclone play 4x4/baseTwoWorkersMaxResources4x4.xml --p0 checkpoint:runs/x/final.pt --p1 Idle
"""

from __future__ import annotations

import numpy as np
import torch

from beclone.engine.actions import UnitAction
from beclone.engine.game import GameState
from beclone.engine.view import View
from beclone.env.representations import make_representation
from beclone.learn import unitmask
from beclone.learn.checkpoint import CheckpointError, load_model
from beclone.learn.model import MaskedCategorical
from beclone.policy import Policy, PolicyError


class CheckpointPolicy(Policy):
    """The network of a checkpoint acting through its representation."""

    acts_only_when_idle = True

    def __init__(
        self,
        path: str,
        greedy: bool = False,
        masking: bool = True,
        unit_masks: bool | None = None,
        seed: int | None = None,
    ):
        super().__init__(seed)
        try:
            self.model, payload = load_model(path)
        except CheckpointError as e:
            raise PolicyError(str(e)) from None
        self.path = path
        self.name = f"checkpoint:{path}"
        self.rep_desc = payload["representation"]
        self.greedy = bool(greedy)
        self.masking = bool(masking)
        # unit-level masks when the network was trained with them (or when asked for)
        self.unit_masks = bool(payload["meta"].get("unit_masks", False) if unit_masks is None else unit_masks)
        self.model.eval()
        self.nvec = tuple(int(n) for n in self.model.nvec)
        self._rep = None
        self._gen = torch.Generator()

    def reset(self, player: int, view: View) -> None:
        super().reset(player, view)
        d = self.rep_desc
        w, h = int(d.get("width", view.width)), int(d.get("height", view.height))
        if (w, h) != (view.width, view.height):
            if not self.model.reads_any_board:
                raise PolicyError(
                    f"checkpoint {self.path}: trained on {w}x{h} boards, cannot play a {view.width}x{view.height} "
                    f"map (its {self.model.config.encoder} network reads one board size; the fcn encoder reads any)"
                )
            w, h = view.width, view.height
        options = dict(d.get("options", {}))
        options["partial"] = bool(view.partial)
        self._rep = make_representation(d["name"], w, h, **options)
        if self.model.reads_any_board:
            self.nvec = tuple(int(n) for n in np.asarray(self._rep.action_nvec).ravel())
            if self.nvec != self.model.cell_block() * (w * h):
                raise PolicyError(
                    f"checkpoint {self.path}: its network's per-cell actions {list(self.model.cell_block())} do not "
                    f"match the {d['name']} representation's on a {w}x{h} board"
                )
        seed = self.rng.randrange(2**31)
        self._gen.manual_seed(seed)
        self._np_rng = np.random.default_rng(seed)

    def logits(self, obs: torch.Tensor) -> torch.Tensor:
        """The network's action logits for a batch of observations (a subclass may combine networks)."""
        return self.model.logits(obs)

    def game_logits(self, gs: GameState, player: int) -> torch.Tensor:
        """The action logits for ``player`` in game ``gs``: :meth:`logits` of its observation (a subclass whose
        networks read other observations may build each one)."""
        obs = torch.from_numpy(np.ascontiguousarray(self._rep.observe(gs, player))[None])
        with torch.no_grad():
            return self.logits(obs)

    def act(self, view: View) -> list[tuple[int, UnitAction]]:
        me = self.player
        if not view.idle_units():
            return []
        # the representation reads a copy of the game as the player sees it (the view's own copy for searches)
        gs = view.game_copy()
        rep = self._rep
        logits = self.game_logits(gs, me)
        if self.unit_masks and rep.name == "global":
            acts, _ = unitmask.sample(rep, [gs], [me], logits.numpy(), self._np_rng, self.greedy)
            return list(rep.decode(gs, me, acts[0]))
        mask = torch.from_numpy(rep.flat_mask(gs, me)[None]) if self.masking else None
        with torch.no_grad():
            dist = MaskedCategorical(logits, self.nvec, mask)
            action = dist.mode() if self.greedy else dist.sample(self._gen)
        return list(rep.decode(gs, me, action[0].numpy()))

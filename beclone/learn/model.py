"""Actor-critic networks and the masked categorical distribution they sample from.

The global agent (the paper's Figure 3, after Huang & Ontañón's global agent) is two
separate networks over the same flattened one-hot observation:

=================  ===============================================================
 part               layers (``hidden = (256, 256)`` by default)
=================  ===============================================================
 input              observation ``(h, w, 5 * n_classes)`` flattened to ``h*w*35``
 policy network     Linear(in, 256) ReLU, Linear(256, 256) ReLU,
                    Linear(256, sum(action_nvec)) -> split into the four logit
                    vectors ``[x (w), y (h), action type, parameter (4)]``
 value network      Linear(in, 256) ReLU, Linear(256, 256) ReLU, Linear(256, 1)
=================  ===============================================================

The convolutional option (``encoder="conv"``) replaces the flattening by a shared
encoder, channels first: Conv2d(C, 32, 3, pad 1) ReLU, Conv2d(32, 64, 3, pad 1)
ReLU, flatten, Linear(64*h*w, hidden[-1]) ReLU, followed by one linear policy
head and one linear value head.

Both work for any representation whose actions are a ``MultiDiscrete`` vector
(``action_nvec``): the policy output is always ``sum(action_nvec)`` logits, split
in ``action_nvec`` order, so the GridNet layout (78 logits per cell) fits too.

:class:`MaskedCategorical` is one categorical per action component. Masked entries
get the logit ``-1e8`` and contribute nothing to the entropy; the joint
log-probability and entropy are sums over components (the paper's equations 1
and 2). Without a mask it is the plain factorised distribution the paper trains.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np
import torch
from torch import nn

MASKED_LOGIT = -1e8
ENCODERS = ("mlp", "conv", "fcn")


@dataclass(frozen=True)
class NetConfig:
    """The network description stored in every checkpoint."""

    #: ``mlp`` (the paper's Figure 3), ``conv`` (a small convolutional encoder) or ``fcn``
    #: (fully convolutional, for per-cell action layouts such as GridNet; see :class:`CellConvNet`).
    encoder: str = "mlp"
    #: Widths of the hidden layers of each MLP (the conv encoder uses the last one, the fcn
    #: encoder the first as its number of channels).
    hidden: tuple[int, ...] = (256, 256)
    #: Observation shape ``(h, w, planes)``.
    observation_shape: tuple[int, ...] = ()
    #: Number of choices of every action component.
    action_nvec: tuple[int, ...] = ()

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["hidden"] = list(self.hidden)
        d["observation_shape"] = list(self.observation_shape)
        d["action_nvec"] = list(self.action_nvec)
        return d

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> NetConfig:
        return cls(
            encoder=str(d["encoder"]),
            hidden=tuple(int(v) for v in d["hidden"]),
            observation_shape=tuple(int(v) for v in d["observation_shape"]),
            action_nvec=tuple(int(v) for v in d["action_nvec"]),
        )


def _mlp(sizes: list[int], out: int, out_gain: float) -> nn.Sequential:
    layers: list[nn.Module] = []
    for a, b in zip(sizes[:-1], sizes[1:]):
        layers += [_init(nn.Linear(a, b), math.sqrt(2)), nn.ReLU()]
    layers.append(_init(nn.Linear(sizes[-1], out), out_gain))
    return nn.Sequential(*layers)


def _init(layer: nn.Module, gain: float) -> nn.Module:
    nn.init.orthogonal_(layer.weight, gain)
    nn.init.zeros_(layer.bias)
    return layer


class CellConvNet(nn.Module):
    """A fully convolutional actor-critic for action layouts with one block of components per cell.

    Every cell's logits come from the features at that cell, so the same pattern
    (a worker beside a resource, an enemy in range) gives the same decision
    anywhere on the board, as gym-microrts's GridNet encoder-decoder. Layers:
    three 3x3 convolutions with dilations 1, 2 and 4 (a receptive field of 15
    cells), each followed by ReLU; the board's mean and max features are
    appended at every cell; a 1x1 convolution with ReLU, then a 1x1 convolution
    to the cell's logits. The value is a linear layer on the board's mean and
    max features after the last hidden layer.

    No layer depends on the board's size, so the network reads a board of any
    size: one trained on 8x8 plays 9x8 or 16x16 boards (:meth:`ActorCritic.reads_any_board`).
    """

    def __init__(self, h: int, w: int, c: int, block: int, width: int):
        super().__init__()
        self.h, self.w, self.block = h, w, block
        layers: list[nn.Module] = []
        for i, d in enumerate((1, 2, 4)):
            layers += [
                _init(nn.Conv2d(c if i == 0 else width, width, 3, padding=d, dilation=d), math.sqrt(2)),
                nn.ReLU(),
            ]
        self.trunk = nn.Sequential(*layers)
        self.mix = nn.Sequential(_init(nn.Conv2d(3 * width, 2 * width, 1), math.sqrt(2)), nn.ReLU())
        self.policy = _init(nn.Conv2d(2 * width, block, 1), 0.01)
        self.value = _init(nn.Linear(4 * width, 1), 1.0)

    def features(self, obs: torch.Tensor) -> torch.Tensor:
        x = self.trunk(obs.permute(0, 3, 1, 2))
        g = torch.cat([x.mean(dim=(2, 3)), x.amax(dim=(2, 3))], dim=1)
        return self.mix(torch.cat([x, g[:, :, None, None].expand(-1, -1, x.shape[2], x.shape[3])], dim=1))

    def logits_of(self, z: torch.Tensor) -> torch.Tensor:
        # (B, block, h, w) -> (B, h*w*block), cell by cell in row-major order
        return self.policy(z).permute(0, 2, 3, 1).reshape(z.shape[0], -1)

    def value_of(self, z: torch.Tensor) -> torch.Tensor:
        return self.value(torch.cat([z.mean(dim=(2, 3)), z.amax(dim=(2, 3))], dim=1)).squeeze(-1)


class ActorCritic(nn.Module):
    """Policy logits and state value from a batch of observations ``(B, h, w, planes)``."""

    def __init__(self, config: NetConfig):
        super().__init__()
        if config.encoder not in ENCODERS:
            raise ValueError(f"network encoder must be one of {ENCODERS}, got {config.encoder!r}")
        if len(config.observation_shape) != 3 or not config.action_nvec:
            raise ValueError("network needs a (h, w, planes) observation shape and a non-empty action_nvec")
        self.config = config
        self.nvec = tuple(config.action_nvec)
        n_in = int(np.prod(config.observation_shape))
        n_out = int(sum(self.nvec))
        if config.encoder == "mlp":
            self.policy_net = _mlp([n_in, *config.hidden], n_out, 0.01)
            self.value_net = _mlp([n_in, *config.hidden], 1, 1.0)
        elif config.encoder == "fcn":
            h, w, c = config.observation_shape
            block = _period(self.nvec)
            if len(self.nvec) != h * w * block:
                raise ValueError(
                    f"the fcn encoder needs one block of action components per board cell (GridNet's layout): "
                    f"{len(self.nvec)} components do not split into {h}x{w} cells"
                )
            self.cells = CellConvNet(h, w, c, int(sum(self.nvec[:block])), config.hidden[0] if config.hidden else 64)
        else:
            h, w, c = config.observation_shape
            width = config.hidden[-1] if config.hidden else 256
            self.encoder = nn.Sequential(
                _init(nn.Conv2d(c, 32, 3, padding=1), math.sqrt(2)),
                nn.ReLU(),
                _init(nn.Conv2d(32, 64, 3, padding=1), math.sqrt(2)),
                nn.ReLU(),
                nn.Flatten(),
                _init(nn.Linear(64 * h * w, width), math.sqrt(2)),
                nn.ReLU(),
            )
            self.policy_head = _init(nn.Linear(width, n_out), 0.01)
            self.value_head = _init(nn.Linear(width, 1), 1.0)

    @property
    def reads_any_board(self) -> bool:
        """Whether the network plays boards of other sizes than it was built for (the fcn encoder)."""
        return self.config.encoder == "fcn"

    def cell_block(self) -> tuple[int, ...]:
        """The action components of one board cell (the fcn encoder's period of ``nvec``)."""
        if not self.reads_any_board:
            raise ValueError(f"a {self.config.encoder} network has no per-cell action block")
        return self.nvec[: _period(self.nvec)]

    def forward(self, obs: torch.Tensor, value_trunk: bool = True) -> tuple[torch.Tensor, torch.Tensor]:
        """``(logits (B, sum(nvec)), value (B,))``.

        ``value_trunk=False``: the value's gradient stops at the layers it shares with the policy (the
        ``fcn`` and ``conv`` encoders), so a value loss trains the value head alone and leaves the
        policy as it is. The ``mlp`` networks share nothing, so it changes nothing there.
        """
        if self.config.encoder == "mlp":
            flat = obs.reshape(obs.shape[0], -1)
            return self.policy_net(flat), self.value_net(flat).squeeze(-1)
        if self.config.encoder == "fcn":
            z = self.cells.features(obs)
            return self.cells.logits_of(z), self.cells.value_of(z if value_trunk else z.detach())
        z = self.encoder(obs.permute(0, 3, 1, 2))
        return self.policy_head(z), self.value_head(z if value_trunk else z.detach()).squeeze(-1)

    def logits(self, obs: torch.Tensor) -> torch.Tensor:
        if self.config.encoder == "mlp":
            return self.policy_net(obs.reshape(obs.shape[0], -1))
        if self.config.encoder == "fcn":
            return self.cells.logits_of(self.cells.features(obs))
        return self.policy_head(self.encoder(obs.permute(0, 3, 1, 2)))

    def value(self, obs: torch.Tensor) -> torch.Tensor:
        if self.config.encoder == "mlp":
            return self.value_net(obs.reshape(obs.shape[0], -1)).squeeze(-1)
        if self.config.encoder == "fcn":
            return self.cells.value_of(self.cells.features(obs))
        return self.value_head(self.encoder(obs.permute(0, 3, 1, 2))).squeeze(-1)


class InverseDynamics(nn.Module):
    """(observation, next observation) -> logits of the action that led from one to the other.

    Layers: the two observations flattened and concatenated, Linear(2*in, hidden[0])
    ReLU, ..., Linear(hidden[-1], sum(nvec)); the output splits like the policy's.
    """

    def __init__(self, config: NetConfig):
        super().__init__()
        self.config = config
        self.nvec = tuple(config.action_nvec)
        n_in = int(np.prod(config.observation_shape))
        self.net = _mlp([2 * n_in, *config.hidden], int(sum(self.nvec)), 0.01)

    def forward(self, obs: torch.Tensor, next_obs: torch.Tensor) -> torch.Tensor:
        b = obs.shape[0]
        return self.net(torch.cat([obs.reshape(b, -1), next_obs.reshape(b, -1)], dim=1))


def _period(nvec: tuple[int, ...]) -> int:
    """The length of the shortest block that ``nvec`` repeats (GridNet: one cell's components)."""
    n = len(nvec)
    for p in range(1, n + 1):
        if n % p == 0 and nvec == nvec[:p] * (n // p):
            return p
    return n


@dataclass
class MaskedCategorical:
    """Independent categoricals over the action components, optionally masked.

    ``logits`` is ``(B, sum(nvec))``; ``mask`` (bool, same shape) marks allowed
    entries. A component whose mask is all false (nothing to decide) is a constant
    uniform distribution: it can be sampled, but its log-probability carries no
    gradient and its entropy counts as 0, as gym-microrts's masked categoricals. When ``nvec`` repeats a block (GridNet's per-cell
    components), the components of all blocks are handled together, one tensor
    operation per component of the block.
    """

    logits: torch.Tensor
    nvec: tuple[int, ...]
    mask: torch.Tensor | None = None
    _parts: list[torch.Tensor] = field(init=False, repr=False)
    _masks: list[torch.Tensor] | None = field(init=False, repr=False)

    def __post_init__(self) -> None:
        nvec = tuple(int(n) for n in self.nvec)
        p = _period(nvec)
        self._block = list(nvec[:p])
        self._reps = len(nvec) // p
        b = self.logits.shape[0]
        shape = (b, self._reps, sum(self._block))
        parts = list(torch.split(self.logits.reshape(shape), self._block, dim=2))
        self._masks = None
        if self.mask is not None:
            masks = list(torch.split(self.mask.bool().reshape(shape), self._block, dim=2))
            for i, m in enumerate(masks):
                live = m.any(dim=2, keepdim=True)
                masked = torch.where(m, parts[i], torch.full_like(parts[i], MASKED_LOGIT))
                # a component with nothing allowed (a GridNet cell without an idle unit, a row with
                # no decision to make) becomes a constant uniform distribution: it can still be
                # sampled, but carries no gradient and no entropy
                parts[i] = torch.where(live, masked, torch.zeros_like(masked).detach())
            self._masks = masks
        # each part: (B, blocks, n) normalised log-probabilities
        self._parts = [q - torch.logsumexp(q, dim=2, keepdim=True) for q in parts]

    def _join(self, cols: list[torch.Tensor]) -> torch.Tensor:
        """``(B, blocks)`` per block component -> ``(B, n_components)`` in ``nvec`` order."""
        return torch.stack(cols, dim=2).reshape(cols[0].shape[0], -1)

    def sample(self, generator: torch.Generator | None = None) -> torch.Tensor:
        """``(B, n_components)`` int64 actions."""
        b, r = self.logits.shape[0], self._reps
        cols = [
            torch.multinomial(q.exp().reshape(b * r, -1), 1, generator=generator).reshape(b, r) for q in self._parts
        ]
        return self._join(cols)

    def mode(self) -> torch.Tensor:
        return self._join([q.argmax(dim=2) for q in self._parts])

    def component_log_probs(self, actions: torch.Tensor) -> torch.Tensor:
        """``(B, n_components)``: log-probability of each component's choice."""
        b = actions.shape[0]
        acts = actions.long().reshape(b, self._reps, len(self._block))
        cols = [q.gather(2, acts[:, :, i : i + 1]).squeeze(2) for i, q in enumerate(self._parts)]
        return self._join(cols)

    def log_prob(self, actions: torch.Tensor) -> torch.Tensor:
        """Joint log-probability: the sum over components (the paper's equation 1)."""
        return self.component_log_probs(actions).sum(dim=1)

    def component_entropies(self) -> torch.Tensor:
        cols = []
        for i, logp in enumerate(self._parts):
            plogp = logp.exp() * logp
            if self._masks is not None:
                plogp = torch.where(self._masks[i], plogp, torch.zeros_like(plogp))
            cols.append(-plogp.sum(dim=2))
        return self._join(cols)

    def kl_from(self, other: MaskedCategorical) -> torch.Tensor:
        """``(B,)``: the sum over components of KL(other || self), over the allowed entries.

        ``other`` must share ``nvec`` and the masks; components with nothing allowed count 0.
        """
        total = None
        for i, (q, o) in enumerate(zip(self._parts, other._parts)):
            term = o.exp() * (o - q)
            if self._masks is not None:
                term = torch.where(self._masks[i], term, torch.zeros_like(term))
            s = term.sum(dim=(1, 2))
            total = s if total is None else total + s
        return total

    def entropy(self) -> torch.Tensor:
        """The sum of the components' entropies (the paper's equation 2, sign made positive)."""
        return self.component_entropies().sum(dim=1)


def build_network(
    observation_shape: tuple[int, ...], action_nvec, encoder: str = "mlp", hidden=(256, 256)
) -> ActorCritic:
    """An :class:`ActorCritic` for a representation's shapes."""
    cfg = NetConfig(
        encoder=encoder,
        hidden=tuple(int(h) for h in hidden),
        observation_shape=tuple(int(s) for s in observation_shape),
        action_nvec=tuple(int(n) for n in np.asarray(action_nvec).ravel()),
    )
    return ActorCritic(cfg)

"""The settings of behaviour cloning and A2C runs, kept apart from the torch code that uses them.

:class:`BCConfig` (``beclone bc``) and :class:`A2CConfig` (``beclone a2c``) are
re-exported by :mod:`beclone.learn.bc` and :mod:`beclone.learn.a2c`; the command
line builds its options from them without importing torch.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any


@dataclass(frozen=True)
class BCConfig:
    """Behaviour cloning settings (``beclone bc --help`` shows the same fields)."""

    #: Dataset folder (from ``beclone demos``).
    data: str = "runs/demos"
    #: More dataset folders of the same representation trained on together with ``data``
    #: (DAgger: datasets recorded with ``demos --driver``, aggregated).
    extra_data: tuple[str, ...] = ()
    #: Run folder to write.
    out: str = "runs/bc"
    epochs: int = 30
    batch_size: int = 256
    lr: float = 1e-3
    #: Fraction of the games held out for validation.
    val_fraction: float = 0.1
    #: Stop after this many epochs without a better validation loss.
    patience: int = 5
    seed: int = 0
    #: Network: ``mlp`` (the paper's), ``conv`` or ``fcn`` (fully convolutional, GridNet only); hidden widths.
    encoder: str = "mlp"
    hidden: tuple[int, ...] = (256, 256)
    #: Apply the recorded masks to the logits in the loss.
    mask_logits: bool = True
    #: Start from this checkpoint's weights instead of a fresh network.
    init: str = ""
    #: Infer the labels with an inverse-dynamics model instead of using the recorded ones.
    inverse_dynamics: bool = False
    #: Labelled dataset (with next observations) that trains the inverse-dynamics model.
    idm_data: str = ""
    idm_epochs: int = 30
    #: Continue from ``out/checkpoints/last.pt`` when it exists.
    resume: bool = True
    threads: int = 1
    progress: bool = False


@dataclass(frozen=True)
class A2CConfig:
    """A2C settings (``beclone a2c --help`` shows the same fields)."""

    #: Map (paper short name 4x4/6x6/8x8 or a map file).
    map: str = "4x4"
    #: Run folder.
    out: str = "runs/a2c"
    #: Total env steps (game cycles summed over envs).
    steps: int = 2_000_000
    num_envs: int = 8
    n_steps: int = 5
    lr: float = 7e-4
    gamma: float = 0.99
    #: Value-loss weight (the paper's beta).
    value_coef: float = 0.25
    #: Entropy weight (the paper's eta).
    entropy_coef: float = 0.1
    max_grad_norm: float = 0.5
    #: Steps at the start during which only the value network learns (the policy, e.g. the
    #: BC weights, is left as it is until the critic's advantages mean something).
    value_warmup: int = 0
    seed: int = 1
    #: BC checkpoint to start from (BeClone); empty = from scratch (HA).
    init: str = ""
    #: Weight of KL(pi_ref || pi) on the visited states, pi_ref a frozen reference network
    #: (AlphaStar's KL to its supervised policy): keeps a fine-tuned clone near what it imitated.
    kl_coef: float = 0.0
    #: The reference checkpoint of ``kl_coef``; empty = ``init``.
    kl_ref: str = ""
    #: Apply the env's masks to the logits when sampling and in the loss.
    masking: bool = False
    #: Unit-level masks (global representation): y given x, type given the unit, direction
    #: given the type, so that every sampled action is a legal command (see unitmask.py).
    unit_masks: bool = False
    #: Opponent: a registered bot, ``checkpoint:PATH`` or ``self``.
    opponent: str = "Idle"
    #: Reward preset (paper, completed, shaped); ``reward_weights`` overrides single weights.
    reward: str = "paper"
    reward_weights: dict[str, float] = field(default_factory=dict)
    max_cycles: int = 2000
    representation: str = "global"
    repr_options: dict[str, Any] = field(default_factory=dict)
    encoder: str = "mlp"
    hidden: tuple[int, ...] = (256, 256)
    #: Evaluation episodes of the final policy (fixed seeds from eval_seed).
    eval_episodes: int = 8
    eval_seed: int = 100_000
    #: Evaluate with the most likely action instead of sampling.
    eval_greedy: bool = False
    #: Steps between metric rows and between checkpoints.
    log_every: int = 20_000
    checkpoint_every: int = 100_000
    #: Continue from ``out/checkpoints/last.pt`` when it exists.
    resume: bool = True
    threads: int = 1
    progress: bool = False
    tensorboard: bool = False

    @property
    def method(self) -> str:
        return "beclone" if self.init else "ha"

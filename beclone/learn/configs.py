"""The settings of behaviour cloning and A2C runs, kept apart from the torch code that uses them.

:class:`BCConfig` (``beclone bc``) and :class:`A2CConfig` (``beclone a2c``) are
re-exported by :mod:`beclone.learn.bc` and :mod:`beclone.learn.a2c`; the command
line builds its options from them without importing torch.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

#: The two ways a network plays in an evaluation: its likeliest actions, or actions drawn from it.
PLAY_MODES = ("greedy", "sampled")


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
    #: Most epochs.
    epochs: int = 30
    #: Mini-batch size.
    batch_size: int = 256
    #: Adam learning rate.
    lr: float = 1e-3
    #: Fraction of the games held out for validation.
    val_fraction: float = 0.1
    #: Stop after this many epochs without a better validation loss.
    patience: int = 5
    #: Seed of the initial weights, the validation split and the shuffling.
    seed: int = 0
    #: Network: ``mlp`` (the paper's), ``conv`` or ``fcn`` (fully convolutional, GridNet only).
    encoder: str = "mlp"
    #: Hidden layer widths.
    hidden: tuple[int, ...] = (256, 256)
    #: Apply the recorded masks to the logits in the loss.
    mask_logits: bool = True
    #: GridNet only: weigh each labelled cell by its action type's frequency to the power minus this
    #: (0: every cell alike; 1: every type alike), the weights' mean over the cells kept at 1. Waits
    #: are most of a game's cells, so a clone trained alike learns to wait where its teacher builds.
    type_balance: float = 0.0
    #: Start from this checkpoint's weights instead of a fresh network.
    init: str = ""
    #: Infer the labels with an inverse-dynamics model instead of using the recorded ones.
    inverse_dynamics: bool = False
    #: Labelled dataset (with next observations) that trains the inverse-dynamics model.
    idm_data: str = ""
    #: Most epochs of the inverse-dynamics model.
    idm_epochs: int = 30
    #: Continue from ``out/checkpoints/last.pt`` when it exists.
    resume: bool = True
    #: Redo the run when ``out`` holds one made with other settings (its outputs there are replaced).
    force: bool = False
    #: Torch threads.
    threads: int = 1
    #: Show a progress bar.
    progress: bool = False


def bc_settings_problem(values: dict[str, Any]) -> str | None:
    """What is wrong with these :class:`BCConfig` field values (the defaults fill the rest), or ``None``.

    ``beclone bc`` and a league plan's ``[bc] options`` are checked by this one rule.
    """
    v = {f: values.get(f, getattr(BCConfig, f)) for f in ("epochs", "batch_size", "val_fraction", "type_balance")}
    for key in ("epochs", "batch_size"):
        x = v[key]
        if isinstance(x, bool) or not isinstance(x, int) or x < 1:
            return f"field {key!r} is {x!r}, expected a positive integer"
    x = v["val_fraction"]
    if isinstance(x, bool) or not isinstance(x, int | float) or not 0 <= x < 1:
        return f"field 'val_fraction' is {x!r}, expected a number in [0, 1)"
    x = v["type_balance"]
    if isinstance(x, bool) or not isinstance(x, int | float) or x < 0:
        return f"field 'type_balance' is {x!r}, expected a number >= 0"
    return None


@dataclass(frozen=True)
class A2CConfig:
    """A2C settings (``beclone a2c --help`` shows the same fields)."""

    #: Map (paper short name 4x4/6x6/8x8 or a map file).
    map: str = "4x4"
    #: Run folder.
    out: str = "runs/a2c"
    #: Total env steps (game cycles summed over envs).
    steps: int = 2_000_000
    #: Parallel games.
    num_envs: int = 8
    #: Processes stepping the games (1: this one; N: beclone.env.workers, the same games
    #: spread over N processes, which pays only with a spare core per process).
    env_workers: int = 1
    #: Rollout horizon per update.
    n_steps: int = 5
    #: Adam learning rate.
    lr: float = 7e-4
    #: Discount.
    gamma: float = 0.99
    #: Value-loss weight (the paper's beta).
    value_coef: float = 0.25
    #: Entropy weight (the paper's eta).
    entropy_coef: float = 0.1
    #: Gradient-norm clip.
    max_grad_norm: float = 0.5
    #: Steps at the start during which only the value network learns (the policy, e.g. the
    #: BC weights, is left as it is until the critic's advantages mean something; with the
    #: fcn and conv encoders only the value head learns then, the layers it shares with the
    #: policy stay as they are).
    value_warmup: int = 0
    #: Whether the value loss trains the layers the value shares with the policy (fcn and conv
    #: encoders). False: the value head learns on the policy's features and only the policy
    #: loss, entropy and KL terms move them, so fitting a new critic cannot unlearn a clone.
    value_trunk: bool = True
    #: Seed of the initial weights, the games and the sampled actions.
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
    #: Override component weights, e.g. shaping_empty_move=0.5.
    reward_weights: dict[str, float] = field(default_factory=dict)
    #: Episode length in cycles.
    max_cycles: int = 2000
    #: Representation: global or gridnet.
    representation: str = "global"
    #: Representation options.
    repr_options: dict[str, Any] = field(default_factory=dict)
    #: Network: mlp, conv or fcn (fully convolutional, GridNet only).
    encoder: str = "mlp"
    #: Hidden layer widths.
    hidden: tuple[int, ...] = (256, 256)
    #: Evaluation episodes of the final policy (fixed seeds from eval_seed).
    eval_episodes: int = 8
    #: Seed of the evaluation episodes.
    eval_seed: int = 100_000
    #: Evaluate with the most likely action instead of sampling.
    eval_greedy: bool = False
    #: Steps between metric rows.
    log_every: int = 20_000
    #: Steps between checkpoints.
    checkpoint_every: int = 100_000
    #: Continue from ``out/checkpoints/last.pt`` when it exists.
    resume: bool = True
    #: Redo the run when ``out`` holds one made with other settings (its outputs there are replaced).
    force: bool = False
    #: Torch threads.
    threads: int = 1
    #: Show a progress bar.
    progress: bool = False
    #: Also write TensorBoard events.
    tensorboard: bool = False

    @property
    def method(self) -> str:
        return "beclone" if self.init else "ha"

"""What a league schedules and what comes back: the backend protocol and its types.

:class:`beclone.league.run.League` (the scheduler) calls a :class:`Backend`;
:class:`beclone.league.stages.LocalBackend` does the work for real, and the
tests use a stand-in. The backends import this module, never the scheduler
(the scheduler loads ``LocalBackend`` only when it is given no backend).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Protocol

from beclone.league.plan import Plan

SELF = "self"  # the self-play candidate: a frozen copy of the learner's current weights


@dataclass(frozen=True)
class GameOutcome:
    """One finished training game, from the learner's side."""

    opponent: str  # member name, or SELF
    score: float  # 1 win, 0.5 draw, 0 loss
    seat: int = 0
    length: int = 0
    ret: float = 0.0
    digest: str = ""  # the game's digest (beclone/match.py); "" when the backend does not know it


@dataclass(frozen=True)
class TrainResult:
    steps: int
    games: list[GameOutcome]
    stats: dict[str, float] = field(default_factory=dict)


@dataclass(frozen=True)
class TrainRequest:
    role: str
    init: Path  # checkpoint to start from
    out: Path  # checkpoint to write
    opponents: list[str]  # member name (or SELF) per env
    specs: dict[str, str]  # member name -> policy spec
    steps: int
    seed: int
    reference: Path | None = None  # the learners' start (the BC member): the KL reference of a2c kl_coef


class Backend(Protocol):
    """The work a league schedules. :class:`beclone.league.stages.LocalBackend` does it for real.

    A backend may also define ``check_plan(plan)``, called before any work, to refuse
    settings it cannot use with a :class:`~beclone.league.plan.PlanError`.
    """

    # ``part`` 0: the demonstrations of ``[demos]``; k: the dataset of ``demos.extra[k-1]``
    def dataset_matches(self, plan: Plan, path: Path, part: int = 0) -> bool: ...

    def collect_demos(self, plan: Plan, out: Path, part: int = 0) -> None: ...

    # one BC run per (seed, out) on ``datasets`` (the demonstrations first); returns the checkpoints written
    def train_bc(self, plan: Plan, datasets: Sequence[Path], runs: Sequence[tuple[int, Path]]) -> list[Path]: ...

    def train(self, plan: Plan, request: TrainRequest) -> TrainResult: ...

    def train_dagger(self, plan: Plan, datasets: Sequence[Path], round: int, driver: Path, out: Path) -> Path: ...

    def evaluate(
        self, plan: Plan, challenger: tuple[str, str], opponents: list[tuple[str, str]], games_dir: Path, seed: int
    ) -> dict[str, float]: ...  # the challenger's score (wins + half the draws) per opponent

    def ratings(self, plan: Plan, games_dir: Path) -> dict[str, dict[str, float]]: ...

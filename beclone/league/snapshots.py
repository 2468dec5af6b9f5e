"""When a learner is frozen into the pool.

A trigger watches two things since the last snapshot: the learner steps
taken, and the outcomes of its recent training games against pool members
(self-play games against its own latest weights are not counted: they say
nothing about the pool). It fires when, in this order:

1. fewer than ``min_steps`` steps were taken: never;
2. ``max_steps`` (if set) steps were taken: always;
3. ``every_steps`` (if set) steps were taken: always;
4. ``win_rate`` (if set) is reached by the mean score over the last ``window``
   games against the pool, once the window is full.

A snapshot clears both the step count and the window. Scores are 1 for a win,
0.5 for a draw and 0 for a loss.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field
from typing import Any

from beclone.league.plan import SnapshotSettings


@dataclass
class SnapshotTrigger:
    settings: SnapshotSettings
    steps: int = 0
    scores: deque = field(default_factory=deque)

    def __post_init__(self) -> None:
        self.scores = deque(self.scores, maxlen=self.settings.window)

    def record_steps(self, n: int) -> None:
        self.steps += n

    def record_game(self, score: float) -> None:
        self.scores.append(float(score))

    @property
    def win_rate(self) -> float | None:
        """Mean score over the window, or None while the window is not full."""
        if len(self.scores) < self.settings.window:
            return None
        return sum(self.scores) / len(self.scores)

    def reason(self) -> str:
        """Why a snapshot is due now ("" if it is not)."""
        s = self.settings
        if self.steps < s.min_steps:
            return ""
        if s.max_steps and self.steps >= s.max_steps:
            return f"max_steps ({self.steps} >= {s.max_steps})"
        if s.every_steps and self.steps >= s.every_steps:
            return f"every_steps ({self.steps} >= {s.every_steps})"
        wr = self.win_rate
        if s.win_rate and wr is not None and wr >= s.win_rate:
            return f"win_rate ({wr:.3f} >= {s.win_rate} over {len(self.scores)} games)"
        return ""

    def due(self) -> bool:
        return bool(self.reason())

    def reset(self) -> None:
        self.steps = 0
        self.scores.clear()

    def to_dict(self) -> dict[str, Any]:
        return {"steps": self.steps, "scores": list(self.scores)}

    @classmethod
    def from_dict(cls, settings: SnapshotSettings, d: dict[str, Any]) -> SnapshotTrigger:
        return cls(settings, int(d.get("steps", 0)), deque(float(x) for x in d.get("scores", [])))

"""Decayed payoff counts between league members, for choosing opponents.

For each ordered pair (a, b) the table keeps games, wins, draws and losses of
``a`` against ``b``, mirrored into (b, a). Every new result first multiplies
both directions' counts by ``decay`` (0.99 in AlphaStar's league: an
exponential moving average, so old results fade as the learner changes), then
adds the game::

    win_rate(a, b) = (wins + 0.5 * draws) / games      0.5 when the pair never met

These counts steer the opponent mix only; ratings come from the stored game
results through the tournament code.
"""

from __future__ import annotations

from typing import Any

_STATS = ("games", "wins", "draws", "losses")


class Payoff:
    def __init__(self, decay: float = 0.99):
        if not 0.0 < decay <= 1.0:
            raise ValueError(f"payoff decay must be in (0, 1], got {decay}")
        self.decay = decay
        self._t: dict[tuple[str, str], list[float]] = {}

    def _cell(self, a: str, b: str) -> list[float]:
        cell = self._t.get((a, b))
        if cell is None:
            cell = self._t[(a, b)] = [0.0, 0.0, 0.0, 0.0]
        return cell

    def update(self, a: str, b: str, score: float) -> None:
        """Record one game of ``a`` against ``b``: score 1 (a won), 0.5 (draw) or 0 (b won)."""
        if score not in (0.0, 0.5, 1.0):
            raise ValueError(f"a game's score must be 0, 0.5 or 1, got {score}")
        ab, ba = self._cell(a, b), self._cell(b, a)
        for cell in (ab, ba):
            for i in range(4):
                cell[i] *= self.decay
        ab[0] += 1
        ba[0] += 1
        if score == 1.0:
            ab[1] += 1
            ba[3] += 1
        elif score == 0.0:
            ab[3] += 1
            ba[1] += 1
        else:
            ab[2] += 1
            ba[2] += 1

    def games(self, a: str, b: str) -> float:
        cell = self._t.get((a, b))
        return cell[0] if cell else 0.0

    def win_rate(self, a: str, b: str) -> float:
        cell = self._t.get((a, b))
        if not cell or cell[0] <= 0:
            return 0.5
        return (cell[1] + 0.5 * cell[2]) / cell[0]

    def matrix(self, names: list[str]) -> list[list[float]]:
        """Row a, column b: win_rate(a, b) (0.5 on the diagonal and for unplayed pairs)."""
        return [[self.win_rate(a, b) for b in names] for a in names]

    def to_dict(self) -> dict[str, Any]:
        return {
            "decay": self.decay,
            "pairs": [[a, b, *cell] for (a, b), cell in sorted(self._t.items())],
        }

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> Payoff:
        p = cls(float(d.get("decay", 0.99)))
        for row in d.get("pairs", []):
            a, b, *cell = row
            if len(cell) != len(_STATS):
                raise ValueError(f"payoff pair {a!r}/{b!r} has {len(cell)} counts, expected {len(_STATS)}")
            p._t[(str(a), str(b))] = [float(x) for x in cell]
        return p

"""What every search policy shares: its budgets, its playout policy and evaluation, and the fog rule.

:class:`SearchPolicy` is a :class:`~beclone.policy.Policy` whose ``act`` copies
the game as its player sees it (:func:`agents.search.forward.search_state`)
and hands the copy to :meth:`SearchPolicy.search`, which a subclass writes. A
search of one's own needs only that method; :class:`Budget` tells it when to
stop, ``self.playout`` and ``self.evaluation`` play and score its states and
``self.rng`` is its only source of random numbers.

Budgets (microRTS's ``AIWithComputationBudget``)
------------------------------------------------

``time_budget``
    seconds per decision (default 0.1, microRTS's 100 ms); None, 0 or less for
    no limit (a configuration file without a null can write 0);
``iterations``
    iterations (playouts) per decision; None, 0 or less (microRTS's -1) for no
    limit.

At least one must be set; the search stops at whichever comes first. With an
iteration budget and no time budget the search is deterministic: the same
seed gives the same decisions, on any machine. A time budget makes the count
depend on the machine's speed. The reference checks the clock after each
iteration and stops once the budget is used up, so it may overrun it by up to
one iteration; :meth:`Budget.spent` instead stops when the next iteration,
at the mean iteration time so far, would end past the budget, and a playout
still running when the budget ends is cut short there and left out of the
statistics, so that one long iteration cannot overrun the budget either. At
least one iteration is started.

Fog
---

Under partial observability the search plays on ``View.game_copy()``: what
the player sees, with unseen units left out. microRTS's NaiveMCTS searches the
full state; here the look-ahead assumes that nothing it cannot see exists, and
it never sees hidden information. When no enemy unit is in sight the copy is
over (one player alone on the board), so every state would score alike: the
policy then plays its playout policy's move on the copy for that cycle, which
with the default RandomBiased playout explores and harvests.

Statistics of the last search are kept in :attr:`SearchPolicy.last`
(:class:`SearchStats`; all zero after a move made without searching), and
summed over the game in :attr:`SearchPolicy.total`.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

from agents.search.actions import PlayerAction
from agents.search.evaluation import EvaluationFunction, evaluation_function
from agents.search.forward import search_state
from agents.search.playout import PlayoutPolicy, playout_policy
from beclone.engine.game import GameState
from beclone.engine.view import View
from beclone.policy import Policy


class Budget:
    """When a search stops: after ``iterations`` iterations or before running past ``seconds`` (see the module)."""

    __slots__ = ("seconds", "iterations", "count", "_start", "_deadline")

    def __init__(self, seconds: float | None, iterations: int | None):
        if seconds is not None and (isinstance(seconds, bool) or not isinstance(seconds, int | float)):
            raise ValueError(f"time_budget must be a number of seconds (0 or less, or None: no limit), not {seconds!r}")
        if iterations is not None and (isinstance(iterations, bool) or not isinstance(iterations, int)):
            raise ValueError(f"iterations must be an integer (0 or less, or None: no limit), not {iterations!r}")
        self.seconds = seconds if seconds is not None and seconds > 0 else None
        self.iterations = iterations if iterations is not None and iterations > 0 else None
        if self.seconds is None and self.iterations is None:
            raise ValueError(
                f"a search needs a time budget or an iteration budget, or both; neither is set "
                f"(time_budget={seconds!r}, iterations={iterations!r})"
            )
        self.count = 0
        self._start = 0.0
        self._deadline = 0.0

    def start(self) -> None:
        """Start a decision's clock and count."""
        self.count = 0
        self._start = time.perf_counter()
        self._deadline = self._start + self.seconds if self.seconds is not None else 0.0

    def spent(self) -> bool:
        """Count one finished iteration; whether the search should stop now."""
        self.count = n = self.count + 1
        if self.iterations is not None and n >= self.iterations:
            return True
        if self.seconds is not None:
            now = time.perf_counter()
            return now + (now - self._start) / n > self._deadline
        return False

    def elapsed(self) -> float:
        return time.perf_counter() - self._start

    @property
    def deadline(self) -> float | None:
        """The ``time.perf_counter()`` value at which the time budget ends; None without one."""
        return self._deadline if self.seconds is not None else None


@dataclass
class SearchStats:
    """Figures of one decision (or, summed, of many)."""

    decisions: int = 0
    iterations: int = 0
    seconds: float = 0.0

    def add(self, other: SearchStats) -> None:
        self.decisions += other.decisions
        self.iterations += other.iterations
        self.seconds += other.seconds


class SearchPolicy(Policy):
    """A policy that decides by searching copies of the game (see the module docstring)."""

    acts_only_when_idle = True

    def __init__(
        self,
        time_budget: float | None = 0.1,
        iterations: int | None = None,
        lookahead: int = 100,
        playout: str | PlayoutPolicy = "RandomBiased",
        evaluation: str | EvaluationFunction = "SimpleSqrtEvaluationFunction3",
        seed: int | None = None,
    ):
        super().__init__(seed)
        self.budget = Budget(time_budget, iterations)
        if not (isinstance(lookahead, int) and lookahead >= 1):
            raise ValueError(f"lookahead must be a positive number of cycles, not {lookahead!r}")
        self.lookahead = lookahead
        self.playout = playout_policy(playout)
        self.evaluation = evaluation_function(evaluation)
        self.last = SearchStats()
        self.total = SearchStats()

    def reset(self, player: int, view: View) -> None:
        super().reset(player, view)
        self.last = SearchStats()
        self.total = SearchStats()

    def act(self, view: View) -> PlayerAction:
        if not view.idle_units():
            return []
        self.budget.start()
        gs = search_state(view)
        if gs.gameover() and not view.gameover():
            # under fog with no enemy in sight: nothing to weigh, play the playout policy's move
            self.last = SearchStats()
            self.playout.begin(gs, self.rng)
            return list(self.playout.actions(gs, view.player))
        pa = self.search(gs, view.player)
        self.last = SearchStats(1, self.budget.count, self.budget.elapsed())
        self.total.add(self.last)
        return pa

    def search(self, gs: GameState, player: int) -> PlayerAction:
        """The player action to play in ``gs``, a copy the search owns; ``self.budget`` is started.

        A search that respects the time budget checks ``self.budget.spent()``
        after each iteration and passes ``self.budget.deadline`` to
        :func:`~agents.search.forward.play_out`, dropping a playout cut short.
        """
        raise NotImplementedError

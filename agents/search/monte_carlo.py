"""MonteCarlo: flat Monte Carlo search over player actions (microRTS's ``ai.montecarlo.MonteCarlo``).

Per decision: list candidate player actions with
:class:`~agents.search.actions.PlayerActionGenerator` (each unit's actions put
in a random order first). When there are more than ``2 * max_actions``
combinations, the candidates are ``max_actions`` random ones (the
generator's ``random``); otherwise all consistent combinations, in the
generator's order, cut down to ``max_actions`` by removing random ones.
``max_actions=None`` keeps every combination (stopping the listing when the
time budget runs out). Then playouts go round-robin over the candidates: the
candidate issued on a copy, ``lookahead`` cycles of the playout policy for both
players, the evaluation times ``0.99 ** (cycles played / 10)``. The decision is
the candidate with the best mean value among those played (the first of
equals).

Defaults are those microRTS lists as the parameters of its MonteCarlo:
100 ms, no iteration budget, ``lookahead=100``, ``max_actions=100``,
RandomBiased playouts, SimpleSqrtEvaluationFunction3. It is built from the same
pieces as :class:`~agents.search.naive_mcts.NaiveMCTS`.
"""

from __future__ import annotations

from agents.search.actions import PlayerAction, PlayerActionGenerator
from agents.search.base import SearchPolicy
from agents.search.evaluation import EvaluationFunction
from agents.search.forward import play_out
from agents.search.playout import PlayoutPolicy
from beclone.engine.game import GameState

DISCOUNT = 0.99  # per 10 cycles of look-ahead


class MonteCarlo(SearchPolicy):
    """Flat Monte Carlo search (see the module docstring)."""

    name = "MonteCarlo"

    def __init__(
        self,
        time_budget: float | None = 0.1,
        iterations: int | None = None,
        lookahead: int = 100,
        max_actions: int | None = 100,
        playout: str | PlayoutPolicy = "RandomBiased",
        evaluation: str | EvaluationFunction = "SimpleSqrtEvaluationFunction3",
        seed: int | None = None,
    ):
        super().__init__(time_budget, iterations, lookahead, playout, evaluation, seed)
        if max_actions is not None and not (isinstance(max_actions, int) and max_actions >= 1):
            raise ValueError(f"max_actions must be a positive integer or None, not {max_actions!r}")
        self.max_actions = max_actions
        self.candidates: list[PlayerAction] = []
        self.counts: list[int] = []
        self.values: list[float] = []

    def candidate_actions(self, gs: GameState, player: int) -> list[PlayerAction]:
        """The player actions the decision chooses among (see the module docstring)."""
        rng = self.rng
        gen = PlayerActionGenerator(gs, player)
        gen.shuffle(rng)
        cap = self.max_actions
        if cap is not None and gen.size > 2 * cap:
            return [gen.random(rng) for _ in range(cap)]
        out = []
        budget = self.budget
        for pa in gen:
            out.append(pa)
            if cap is not None and len(out) >= 2 * cap:
                break
            if (
                cap is None
                and budget.seconds is not None
                and len(out) % 1000 == 0
                and budget.elapsed() > budget.seconds
            ):
                break
        while cap is not None and len(out) > cap:
            out.pop(rng.randrange(len(out)))
        return out

    def search(self, gs: GameState, player: int) -> PlayerAction:
        cands = self.candidates = self.candidate_actions(gs, player)
        n = len(cands)
        counts = self.counts = [0] * n
        values = self.values = [0.0] * n
        rng = self.rng
        playout = self.playout
        evaluate = self.evaluation.evaluate
        lookahead = self.lookahead
        budget = self.budget
        deadline = budget.deadline
        run = 0
        while True:
            i = run % n
            g = gs.clone()
            g.issue(player, cands[i])
            t0 = g.time
            playout.begin(g, rng)
            if not play_out(g, playout, t0 + lookahead, deadline) and g.time < t0 + lookahead:
                break  # cut short by the time budget
            values[i] += evaluate(player, 1 - player, g) * DISCOUNT ** ((g.time - t0) / 10.0)
            counts[i] += 1
            run += 1
            if budget.spent():
                break
        best = 0  # with no playout finished, the first candidate
        bm = None
        for i in range(n):
            if counts[i]:
                m = values[i] / counts[i]
                if bm is None or m > bm:
                    best, bm = i, m
        return list(cands[best])

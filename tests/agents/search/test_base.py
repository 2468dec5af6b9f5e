"""Budgets and the SearchPolicy frame a search of one's own is built on."""

import time

import pytest

from agents.search.actions import PlayerActionGenerator
from agents.search.base import Budget, SearchPolicy
from agents.search.forward import play_out
from beclone.match import play_match
from beclone.policy import make_policy


def test_iteration_budget_counts_iterations():
    b = Budget(None, 3)
    b.start()
    assert [b.spent() for _ in range(3)] == [False, False, True]
    assert b.count == 3


def test_time_budget_stops_before_an_iteration_would_overrun():
    b = Budget(0.05, None)
    b.start()
    n = 0
    while True:
        time.sleep(0.012)
        n += 1
        if b.spent():
            break
    # iterations of at least 12 ms: after the fourth (48 ms or later) a fifth would end past 50 ms
    assert 1 <= n <= 4 and b.count == n
    assert b.elapsed() >= 0.012 * n


def test_both_budgets_whichever_first():
    b = Budget(10.0, 2)
    b.start()
    assert not b.spent() and b.spent()


def test_zero_or_less_is_no_limit():
    assert Budget(0, 5).seconds is None and Budget(-1, 5).seconds is None
    assert Budget(0.2, 0).iterations is None and Budget(0.2, -1).iterations is None
    b = Budget(0, 2)
    b.start()
    assert b.deadline is None and not b.spent() and b.spent()


@pytest.mark.parametrize(
    ("seconds", "iterations", "message"),
    [
        (None, None, "neither is set"),
        (0, None, "neither is set"),
        (-1.0, 0, "neither is set"),
        (None, 2.5, "iterations must be an integer"),
        ("fast", 3, "time_budget must be a number"),
    ],
)
def test_bad_budgets(seconds, iterations, message):
    with pytest.raises(ValueError, match=message):
        Budget(seconds, iterations)


class OnePly(SearchPolicy):
    """A search of one's own from the shared pieces: each candidate action played out once, the best kept."""

    name = "OnePly"

    def search(self, gs, player):
        best, best_value = [], None
        for pa in PlayerActionGenerator(gs, player):
            g = gs.clone()
            g.issue(player, pa)
            self.playout.begin(g, self.rng)
            play_out(g, self.playout, g.time + self.lookahead)
            value = self.evaluation.evaluate(player, 1 - player, g)
            if best_value is None or value > best_value:
                best, best_value = pa, value
            if self.budget.spent():
                break
        return best


def test_a_search_of_ones_own_plays_through_the_frame():
    bot = OnePly(time_budget=None, iterations=8, lookahead=30, seed=0)
    r = play_match("8x8/basesWorkers8x8.xml", bot, make_policy("Idle"), max_cycles=300, seed=0)
    assert r.fault == "" and bot.total.decisions > 5
    assert bot.total.iterations <= 8 * bot.total.decisions
    assert r.players[0].produced > 0
    with pytest.raises(ValueError, match="lookahead"):
        OnePly(lookahead=0)

import pytest

from beclone.league.payoff import Payoff


def test_unplayed_pairs_default_to_half():
    p = Payoff()
    assert p.win_rate("a", "b") == 0.5
    assert p.matrix(["a", "b"]) == [[0.5, 0.5], [0.5, 0.5]]


def test_counts_mirror_and_draws_count_half():
    p = Payoff(decay=1.0)
    p.update("a", "b", 1.0)
    p.update("a", "b", 0.5)
    p.update("b", "a", 1.0)
    p.update("a", "b", 0.0)
    # a: 1 win, 1 draw, 2 losses in 4 games
    assert p.games("a", "b") == p.games("b", "a") == 4
    assert p.win_rate("a", "b") == pytest.approx(1.5 / 4)
    assert p.win_rate("b", "a") == pytest.approx(2.5 / 4)


def test_decay_is_an_exponential_moving_average():
    p = Payoff(decay=0.5)
    p.update("a", "b", 1.0)  # games 1, wins 1
    p.update("a", "b", 0.0)  # games 1.5, wins 0.5, losses 1
    p.update("a", "b", 0.0)  # games 1.75, wins 0.25, losses 1.5
    assert p.games("a", "b") == pytest.approx(1.75)
    assert p.win_rate("a", "b") == pytest.approx(0.25 / 1.75)
    assert p.win_rate("b", "a") == pytest.approx(1.5 / 1.75)


def test_round_trip_and_bad_scores():
    p = Payoff(decay=0.9)
    p.update("x", "y", 1.0)
    q = Payoff.from_dict(p.to_dict())
    assert q.decay == 0.9 and q.win_rate("x", "y") == p.win_rate("x", "y") == 1.0
    with pytest.raises(ValueError):
        p.update("x", "y", 0.7)
    with pytest.raises(ValueError):
        Payoff(decay=0.0)

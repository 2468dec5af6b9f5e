import math
import random

import pytest

from beclone.tournament.ratings import expected_score, fit_ratings, win_probability


def _games():
    out = []
    out += [("A", "B", 1.0)] * 7 + [("A", "B", 0.0)] * 3
    out += [("B", "C", 1.0)] * 6 + [("B", "C", 0.5)] * 2 + [("C", "B", 1.0)] * 2
    out += [("A", "C", 1.0)] * 8 + [("C", "A", 0.5)] * 2
    return out


def test_two_players_match_the_closed_form():
    r = fit_ratings([("A", "B", 1.0)] * 3 + [("B", "A", 1.0)], prior_sd=1e7)
    assert r.rating["A"] - r.rating["B"] == pytest.approx(400 * math.log10(3), abs=1e-3)
    assert r.rating["A"] + r.rating["B"] == pytest.approx(0, abs=1e-6)
    p, lo, hi = r.win_probability("A", "B")
    assert p == pytest.approx(0.75, abs=1e-6) and lo < p < hi


def test_order_independent_and_ordered_by_strength():
    games = _games()
    ref = fit_ratings(games)
    rng = random.Random(1)
    for _ in range(5):
        g = games[:]
        rng.shuffle(g)
        other = fit_ratings(g)
        assert other.rating == ref.rating and other.ci95 == ref.ci95
    assert ref.ranked() == ["A", "B", "C"]
    assert sum(ref.rating.values()) == pytest.approx(0, abs=1e-9)
    assert all(v > 0 for v in ref.ci95.values())


def test_unbeaten_player_gets_a_finite_rating_and_more_games_narrow_intervals():
    few = fit_ratings([("A", "B", 1.0)] * 4)
    many = fit_ratings([("A", "B", 1.0)] * 40 + [("B", "A", 1.0)] * 40)
    assert math.isfinite(few.rating["A"]) and few.rating["A"] > 0
    assert many.ci95["A"] < few.ci95["A"]


def test_anchor_and_win_probability():
    r = fit_ratings(_games(), anchor="C", anchor_rating=0.0)
    free = fit_ratings(_games())
    assert r.rating["C"] == 0.0 and r.ci95["C"] == pytest.approx(0.0, abs=1e-9)
    assert r.rating["A"] - r.rating["B"] == pytest.approx(free.rating["A"] - free.rating["B"])
    assert r.diff("A", "B")[1] == pytest.approx(free.diff("A", "B")[1])
    p, lo, hi = win_probability(r, "A", "C")
    q, qlo, qhi = win_probability(r, "C", "A")
    assert p > 0.5 and p + q == pytest.approx(1.0) and lo == pytest.approx(1 - qhi)
    assert expected_score(0.0) == 0.5


def test_players_without_games_and_bad_input():
    r = fit_ratings([("A", "B", 0.5)], players=["A", "B", "Z"])
    assert r.rating["Z"] == pytest.approx(0.0, abs=1e-9) and r.games["Z"] == 0
    with pytest.raises(ValueError):
        fit_ratings([("A", "B", 0.7)])
    with pytest.raises(ValueError):
        fit_ratings([("A", "B", 1.0)], players=["A"])

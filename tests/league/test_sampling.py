import random

import pytest

from beclone.league.payoff import Payoff
from beclone.league.plan import ExploiterSettings, MixSettings
from beclone.league.pool import Member, Pool
from beclone.league.sampling import combine, exploiter_mix, main_mix, normalise, pfsp, weighting


def make_pool():
    return Pool(
        [
            Member("A", "scripted", spec="A"),
            Member("B", "scripted", spec="B"),
            Member("bc", "bc", checkpoint="bc/bc.pt"),
            Member("main-g1", "snapshot", checkpoint="s/1.pt", role="main", generation=1),
            Member("main-g2", "snapshot", checkpoint="s/2.pt", role="main", generation=2),
        ]
    )


def make_payoff():
    """main's win rates: g1 0.75, g2 0.25, bc unplayed (0.5), A 1.0, B 0.5."""
    p = Payoff(decay=1.0)
    for opp, scores in {"main-g1": [1, 1, 1, 0], "main-g2": [1, 0, 0, 0], "A": [1, 1, 1, 1], "B": [1, 0]}.items():
        for s in scores:
            p.update("main", opp, float(s))
    return p


def test_weighting_functions():
    assert weighting("hard", 2.0)(0.25) == pytest.approx(0.5625)
    assert weighting("hard", 3.0)(0.5) == pytest.approx(0.125)
    assert weighting("var")(0.25) == pytest.approx(0.1875)
    assert weighting("linear")(0.25) == pytest.approx(0.75)
    assert weighting("linear_capped")(0.25) == 0.5
    assert weighting("linear_capped")(0.75) == pytest.approx(0.25)
    with pytest.raises(ValueError):
        weighting("soft")


def test_pfsp_and_the_uniform_fallback():
    assert pfsp([0.75, 0.25, 0.5], "hard") == pytest.approx([0.0625 / 0.875, 0.5625 / 0.875, 0.25 / 0.875])
    assert pfsp([0.75, 0.25, 0.5], "var") == pytest.approx([0.1875 / 0.625, 0.1875 / 0.625, 0.25 / 0.625])
    # every win rate 1.0: (1 - x)^2 sums to 0, so uniform instead of 0 / 0
    assert pfsp([1.0, 1.0, 1.0, 1.0], "hard") == [0.25] * 4
    assert pfsp([0.0, 1.0], "var") == [0.5, 0.5]
    assert normalise([]) == []


def test_main_mix_hard_on_a_hand_computed_table():
    mix = main_mix(MixSettings(), "main", make_pool(), make_payoff(), latest="self")
    probs = mix.probabilities
    # pfsp weights (1-x)^2: g1 .0625, g2 .5625, bc .25, A 0, B .25 (sum 1.125); scripted uniform over A, B
    expected = {
        "self": 0.35,
        "main-g1": 0.5 * 0.0625 / 1.125,
        "main-g2": 0.5 * 0.5625 / 1.125,
        "bc": 0.5 * 0.25 / 1.125,
        "A": 0.0 + 0.15 / 2,
        "B": 0.5 * 0.25 / 1.125 + 0.15 / 2,
    }
    assert set(probs) == set(expected)
    for k, v in expected.items():
        assert probs[k] == pytest.approx(v), k
    assert sum(probs.values()) == pytest.approx(1.0)


def test_main_mix_var_with_weighted_scripted_share():
    settings = MixSettings(self_play=0.2, pfsp=0.6, scripted=0.2, weighting="var", scripted_weights={"A": 3.0})
    probs = main_mix(settings, "main", make_pool(), make_payoff(), latest="self").probabilities
    # var weights: g1 .1875, g2 .1875, bc .25, A 0, B .25 (sum .875); scripted: A 3, B 0 (unlisted)
    assert probs["self"] == pytest.approx(0.2)
    assert probs["main-g1"] == pytest.approx(0.6 * 0.1875 / 0.875)
    assert probs["main-g2"] == pytest.approx(0.6 * 0.1875 / 0.875)
    assert probs["bc"] == pytest.approx(0.6 * 0.25 / 0.875)
    assert probs["A"] == pytest.approx(0.2)
    assert probs["B"] == pytest.approx(0.6 * 0.25 / 0.875)


def test_empty_branch_hands_its_share_to_the_others():
    pool = Pool([Member("A", "scripted", spec="A"), Member("B", "scripted", spec="B")])
    settings = MixSettings(pfsp_scripted=False)  # pfsp has no snapshot, no bc, no scripted: empty
    mix = main_mix(settings, "main", pool, Payoff(), latest="self")
    assert [b.name for b in mix.branches] == ["self_play", "scripted"]
    probs = mix.probabilities
    assert probs["self"] == pytest.approx(0.35 / 0.5)
    assert probs["A"] == probs["B"] == pytest.approx(0.15 / 0.5 / 2)


def test_max_snapshots_keeps_only_the_newest():
    settings = MixSettings(self_play=0.0, pfsp=1.0, scripted=0.0, pfsp_scripted=False, weighting="linear")
    probs = main_mix(settings, "main", make_pool(), make_payoff(), latest="self", max_snapshots=1).probabilities
    # candidates main-g2 (x=.25 -> .75) and bc (x=.5 -> .5)
    assert probs == pytest.approx({"main-g2": 0.6, "bc": 0.4})


def test_exploiter_mix():
    p = Payoff(decay=1.0)
    p.update("exploiter", "main-g1", 1.0)  # x = 1 -> var weight 0
    probs = exploiter_mix(
        ExploiterSettings(enabled=True, steps=1, vs_main=0.5), "exploiter", make_pool(), p
    ).probabilities
    # vs_main: latest main snapshot; pfsp var over g1 (0) and g2 (unplayed: .25)
    assert probs == pytest.approx({"main-g2": 1.0, "main-g1": 0.0})
    with pytest.raises(ValueError):
        exploiter_mix(ExploiterSettings(), "exploiter", Pool([Member("A", "scripted", spec="A")]), p)


def test_sampling_follows_the_probabilities_and_is_seeded():
    mix = main_mix(MixSettings(), "main", make_pool(), make_payoff(), latest="self")
    draws = mix.sample(random.Random(5), 40000)
    assert draws[:50] == mix.sample(random.Random(5), 50)
    for name, p in mix.probabilities.items():
        assert draws.count(name) / len(draws) == pytest.approx(p, abs=0.01), name
    assert "A" in mix.to_dict()["branches"][2]["candidates"]


def test_combine_refuses_a_mix_with_nothing_to_play():
    with pytest.raises(ValueError):
        combine("main", [("pfsp", 1.0, [], [])])

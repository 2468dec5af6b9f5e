"""The league's evaluation: the protocol's table, its checks, and the rule against replaying training games."""

import pytest

from beclone.league.evaluation import (
    check_unseen_maps,
    gauntlet_scores,
    opening_problem,
    protocol_lines,
    protocol_table,
)
from beclone.league.plan import PlanError, parse_plan

PLAN = {
    "league": {"name": "t", "maps": ["8x8/basesWorkers8x8.xml"]},
    "demos": {"experts": ["WorkerRush"]},
    "pool": {"scripted": ["Idle", "WorkerRush"]},
    "snapshots": {"every_steps": 100},
}


def _plan(**evaluation):
    raw = {k: dict(v) for k, v in PLAN.items()}
    raw["bc"] = evaluation.pop("bc", {})
    raw["evaluation"] = evaluation
    return parse_plan(raw, "t.toml")


def _rec(p0, p1, winner, mp, digest):
    return {"match_id": digest + p0, "map": mp, "p0": p0, "p1": p1, "winner": winner, "digest": digest}


def test_protocol_table_splits_modes_seats_and_maps_and_counts_distinct_games():
    greedy = [_rec("m", "Idle", 0, "basesWorkers8x8", "g1") for _ in range(3)]  # one game, three times
    greedy += [_rec("Idle", "m", 1, "basesWorkers8x8", "g2"), _rec("Idle", "m", 0, "basesWorkers8x8A", "g3")]
    sampled = [_rec("m", "Idle", -1, "basesWorkers8x8", f"s{i}") for i in range(2)]
    sampled.append({k: v for k, v in _rec("Idle", "m", 1, "basesWorkers8x8", "x").items() if k != "digest"})
    table = protocol_table({"greedy": greedy, "sampled": sampled}, "m", ["8x8/basesWorkers8x8.xml"])
    g = table[("Idle", "greedy", "trained")]
    assert (g["seat 0"].n, len(g["seat 0"].keys), g["seat 0"].w) == (3, 1, 3)
    assert (g["seat 1"].n, g["seat 1"].w, g["both"].n, len(g["both"].keys)) == (1, 1, 4, 2)
    assert g["both"].text() == "100% (4-0-0, 2 distinct)"
    u = table[("Idle", "greedy", "unseen")]
    assert u["seat 1"].text() == "0% (0-0-1, 1 distinct)" and u["seat 0"].text() == "-"
    s = table[("Idle", "sampled", "trained")]
    assert s["seat 0"].text() == "50% (0-2-0, 2 distinct)" and s["seat 1"].text() == "100% (1-0-0, distinct ?)"
    lines = protocol_lines("m", {"greedy": greedy}, _plan())
    assert any(line.startswith("| Idle | greedy | unseen |") for line in lines)
    assert "Not played: sampled" in lines[-1]


def test_gauntlet_scores_count_wins_and_half_draws():
    recs = [_rec("m", "Idle", 0, "x", "a"), _rec("Idle", "m", -1, "x", "b"), _rec("m", "m", 0, "x", "c")]
    assert gauntlet_scores(recs, "m") == {"Idle": 0.75}


def test_greedy_gauntlets_need_an_opening_when_dagger_plays_greedy_games():
    risky = _plan(greedy=True, bc={"dagger_rounds": 1, "dagger_greedy_games": 1, "dagger_games": 2})
    assert "evaluation.opening" in opening_problem(risky)
    opened = _plan(greedy=True, opening=20, bc={"dagger_rounds": 1, "dagger_greedy_games": 1, "dagger_games": 2})
    assert opening_problem(opened) == "" and opening_problem(_plan(greedy=True)) == ""
    with pytest.raises(PlanError, match="evaluation.opening"):
        _plan(opening=-1)


def test_unseen_maps_are_checked():
    plan = _plan()
    assert check_unseen_maps(plan, ["8x8/basesWorkers8x8A.xml"]) == ("8x8/basesWorkers8x8A.xml",)
    with pytest.raises(PlanError, match="unseen_maps\\[0\\].*4x4"):
        check_unseen_maps(plan, ["4x4/basesWorkers4x4.xml"])
    with pytest.raises(PlanError, match="league.maps"):
        check_unseen_maps(plan, ["8x8/basesWorkers8x8.xml"])
    with pytest.raises(PlanError, match="unseen_maps\\[0\\]"):
        check_unseen_maps(plan, ["8x8/nope.xml"])
    with pytest.raises(PlanError, match="league.maps"):
        _plan(unseen_maps=["8x8/basesWorkers8x8.xml"])
    # fully convolutional networks read any board: their unseen maps may have other sizes
    fcn = _plan(bc={"options": {"encoder": "fcn", "hidden": [16]}})
    assert check_unseen_maps(fcn, ["NoWhereToRun9x8.xml", "4x4/basesWorkers4x4.xml"]) == (
        "NoWhereToRun9x8.xml",
        "4x4/basesWorkers4x4.xml",
    )
    with pytest.raises(PlanError, match='encoder = "fcn" reads any size'):
        check_unseen_maps(plan, ["NoWhereToRun9x8.xml"])

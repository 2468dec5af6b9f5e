from beclone.engine.maps import load_map
from beclone.learn.evaluate import (
    CeilingHarvester,
    ceiling,
    fmt,
    play_scripted,
    single_worker_bound,
    summarise,
)


def test_paper_map_ceilings_are_exact():
    # one worker next to both pile and base loops in 20 + 10 cycles; 2000 // 30 = 66 each
    c4 = ceiling("4x4")
    assert (c4.returned, c4.bound_returned, c4.exact) == (132, 132, True)
    assert c4.r == c4.bound_r == 266  # 134 harvests (2 never returned) + 132 returns issued
    c6, c8 = ceiling("6x6"), ceiling("8x8")
    assert (c6.returned, c6.bound_returned) == (56, 56)
    assert (c8.returned, c8.bound_returned) == (36, 36)
    assert c6.exact and c8.exact


def test_single_worker_bound_by_hand():
    gs = load_map("6x6/baseTwoWorkersMaxResources6x6.xml").new_game()
    worker = next(u for u in gs.units if u.type.name == "Worker" and (u.x, u.y) == (0, 2))
    # 1 move + harvest + 2 moves + return = 60 cycles, then a 70-cycle loop
    assert single_worker_bound(gs, worker.id, 2000) == 1 + (2000 - 60) // 70
    assert single_worker_bound(gs, worker.id, 59) == 0


def test_harvester_metrics_and_summary():
    s = play_scripted("4x4", CeilingHarvester(), max_cycles=200)
    assert s["first_harvest"] == 20 and s["first_return"] == 30
    row = summarise([s, {"first_harvest": None, "first_return": None, "r": 0, "returned": 0}])
    assert row["t_first_harvest"] == 20 and row["returned"] == s["returned"] / 2
    assert summarise([{"first_harvest": None, "first_return": None, "r": 0, "returned": 0}])["t_first_return"] is None
    assert fmt(None) == "-" and fmt(1.234) == "1.23"

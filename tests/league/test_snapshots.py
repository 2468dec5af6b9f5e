from beclone.league.plan import SnapshotSettings
from beclone.league.snapshots import SnapshotTrigger


def test_every_k_steps():
    t = SnapshotTrigger(SnapshotSettings(every_steps=100))
    t.record_steps(99)
    assert not t.due()
    t.record_steps(1)
    assert t.reason().startswith("every_steps")
    t.reset()
    assert t.steps == 0 and not t.due()


def test_win_rate_needs_a_full_window_and_the_threshold():
    t = SnapshotTrigger(SnapshotSettings(win_rate=0.75, window=4))
    for s in (1, 1, 1):
        t.record_game(s)
    assert t.win_rate is None and not t.due()
    t.record_game(0)  # window 1,1,1,0 -> 0.75
    assert t.win_rate == 0.75 and t.reason().startswith("win_rate")
    t.record_game(0)  # window slides: 1,1,0,0 -> 0.5
    assert t.win_rate == 0.5 and not t.due()


def test_min_steps_holds_back_a_win_rate_snapshot_and_max_steps_forces_one():
    t = SnapshotTrigger(SnapshotSettings(win_rate=0.5, window=2, min_steps=50, max_steps=200))
    t.record_game(1)
    t.record_game(1)
    t.record_steps(49)
    assert not t.due()
    t.record_steps(1)
    assert t.reason().startswith("win_rate")
    t.reset()
    t.record_game(0)
    t.record_game(0)
    t.record_steps(199)
    assert not t.due()
    t.record_steps(1)
    assert t.reason().startswith("max_steps")


def test_draws_score_half_and_state_round_trips():
    s = SnapshotSettings(win_rate=0.5, window=2)
    t = SnapshotTrigger(s)
    t.record_game(0.5)
    t.record_game(0.5)
    t.record_steps(7)
    assert t.due()
    u = SnapshotTrigger.from_dict(s, t.to_dict())
    assert u.steps == 7 and list(u.scores) == [0.5, 0.5] and u.due()
    assert SnapshotTrigger.from_dict(s, {}).steps == 0

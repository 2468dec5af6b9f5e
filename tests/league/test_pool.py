from pathlib import Path

import pytest

from beclone.league.pool import Member, Pool, PoolError


def test_members_keep_their_order_and_roles():
    pool = Pool([Member("Idle", "scripted", spec="Idle"), Member("bc", "bc", checkpoint="bc/final.pt")])
    pool.add(Member("main-g1", "snapshot", checkpoint="snapshots/main-g1.pt", role="main", generation=1, parent="bc"))
    pool.add(Member("exploiter-g1", "snapshot", checkpoint="snapshots/e1.pt", role="exploiter", generation=1))
    pool.add(Member("main-g2", "snapshot", checkpoint="snapshots/main-g2.pt", role="main", generation=2))
    assert pool.names() == ["Idle", "bc", "main-g1", "exploiter-g1", "main-g2"]
    assert [m.name for m in pool.snapshots("main")] == ["main-g1", "main-g2"]
    assert pool.latest("main").name == "main-g2" and pool.latest("nobody") is None
    assert [m.name for m in pool.scripted()] == ["Idle"]
    again = Pool.from_list(pool.to_list())
    assert again.to_list() == pool.to_list()


def test_policy_specs_resolve_checkpoints_under_the_folder(tmp_path):
    m = Member("main-g1", "snapshot", checkpoint="snapshots/main-g1.pt", role="main")
    assert m.policy_spec(tmp_path) == f"checkpoint:{(tmp_path / 'snapshots/main-g1.pt').resolve()}"
    assert Member("WorkerRush", "scripted", spec="WorkerRush").policy_spec(Path("x")) == "WorkerRush"


def test_bad_members_are_refused():
    pool = Pool([Member("Idle", "scripted", spec="Idle")])
    with pytest.raises(PoolError, match="already has"):
        pool.add(Member("Idle", "scripted", spec="Idle"))
    with pytest.raises(PoolError, match="kind must be"):
        pool.add(Member("x", "human", spec="x"))
    with pytest.raises(PoolError, match="needs a checkpoint"):
        pool.add(Member("s", "snapshot"))
    with pytest.raises(PoolError, match="needs a policy spec"):
        pool.add(Member("s", "scripted"))
    with pytest.raises(PoolError, match="no member 'nope'"):
        pool["nope"]
    with pytest.raises(PoolError, match="member 0 is not a pool record"):
        Pool.from_list([{"name": "a", "bogus": 1}])

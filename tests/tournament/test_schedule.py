import dataclasses

from beclone.tournament.config import parse_config
from beclone.tournament.schedule import build_schedule, derive_seed, pairings


def _cfg(**over):
    raw = {"participants": ["A", "B", "C"], "maps": ["8x8/basesWorkers8x8.xml", "4x4/basesWorkers4x4.xml"], "games": 4}
    raw.update(over)
    return parse_config(raw, "t.toml")


def test_every_pairing_from_both_seats_with_the_same_seed():
    games = build_schedule(_cfg())
    assert len(games) == 3 * 2 * 2 * 2  # pairs * maps * rounds * seats
    by_key = {}
    for g in games:
        key = (frozenset((g.p0.name, g.p1.name)), g.map_path, g.round)
        by_key.setdefault(key, []).append(g)
    assert len(by_key) == 12
    for pair in by_key.values():
        assert len(pair) == 2
        a, b = pair
        assert (a.p0.name, a.p1.name) == (b.p1.name, b.p0.name)
        assert a.seed == b.seed and a.match_id != b.match_id
    assert len({g.match_id for g in games}) == len(games)
    assert len({g.seed for g in games}) == 12


def test_seeds_and_ids_do_not_depend_on_order_or_other_participants():
    one = {(g.p0.name, g.p1.name, g.map_path, g.round): (g.seed, g.match_id) for g in build_schedule(_cfg())}
    other = _cfg(participants=["C", "D", "B", "A"])
    two = {(g.p0.name, g.p1.name, g.map_path, g.round): (g.seed, g.match_id) for g in build_schedule(other)}
    for k, v in one.items():
        assert two[k] == v
    assert build_schedule(_cfg()) == build_schedule(_cfg())


def test_ids_change_with_what_decides_the_game():
    base = {g.match_id for g in build_schedule(_cfg())}
    assert base.isdisjoint(g.match_id for g in build_schedule(_cfg(seed=1)))
    assert base.isdisjoint(g.match_id for g in build_schedule(_cfg(max_cycles=10)))
    assert base.isdisjoint(
        g.match_id
        for g in build_schedule(_cfg(participants=["A", "B", {"name": "C", "spec": "Idle"}]))
        if "C" in (g.p0.name, g.p1.name)
    )
    # more games only add rounds
    assert base < {g.match_id for g in build_schedule(_cfg(games=6))}
    opened = build_schedule(_cfg(opening=20))
    assert base.isdisjoint(g.match_id for g in opened) and {g.opening for g in opened} == {20}


def test_seed_function():
    assert derive_seed(0, "a", "b", "m", 0) == derive_seed(0, "b", "a", "m", 0)
    assert derive_seed(0, "a", "b", "m", 0) != derive_seed(0, "a", "b", "m", 1)
    assert 0 <= derive_seed(5, "x", "y", "m", 3) < 2**31


def test_gauntlet_and_self_play():
    g = _cfg(format="gauntlet", gauntlet="B")
    assert [(a.name, b.name) for a, b in pairings(g)] == [("B", "A"), ("B", "C")]
    s = dataclasses.replace(_cfg(), self_play=True)
    pairs = [(a.name, b.name) for a, b in pairings(s)]
    assert ("A", "A") in pairs and len(pairs) == 6
    games = build_schedule(s)
    selfs = [x for x in games if x.p0.name == x.p1.name]
    assert len(selfs) == 3 * 2 * 2  # one game per round: swapping identical seats is the same game


def test_map_placeholder_in_specs():
    cfg = _cfg(participants=["A", {"name": "N", "spec": "checkpoint:runs/{map}/final.pt"}])
    specs = {(g.map_label, g.p1.spec if g.p1.name == "N" else g.p0.spec) for g in build_schedule(cfg)}
    assert specs == {
        ("basesWorkers8x8", "checkpoint:runs/basesWorkers8x8/final.pt"),
        ("basesWorkers4x4", "checkpoint:runs/basesWorkers4x4/final.pt"),
    }


def test_map_folder_placeholder():
    cfg = _cfg(participants=["A", {"name": "N", "spec": "checkpoint:runs/{map_folder}-x/{map}.pt"}])
    specs = {g.p0.spec for g in build_schedule(cfg) if g.p0.name == "N"}
    assert specs == {"checkpoint:runs/8x8-x/basesWorkers8x8.pt", "checkpoint:runs/4x4-x/basesWorkers4x4.pt"}


def test_a_packaged_agent_is_identified_by_its_weights(tmp_path, monkeypatch):
    # new weights under the same name are another player: the games' ids change, so no stale game is reused
    import hashlib

    import beclone.trained as trained
    from beclone.tournament.schedule import file_hash

    shipped = trained.packaged_model("BeClone-8x8")
    assert shipped is not None and file_hash("BeClone-8x8") == hashlib.sha256(shipped.read_bytes()).hexdigest()
    assert trained.packaged_model("WorkerRush") is None and file_hash("WorkerRush") == ""
    model = tmp_path / "model.pt"
    monkeypatch.setattr(trained, "packaged_model", lambda name: model if name == "Mine" else None)
    cfg = _cfg(participants=["Mine", "Idle"], games=2)
    model.write_bytes(b"weights one")
    first = {g.match_id for g in build_schedule(cfg)}
    assert first == {g.match_id for g in build_schedule(cfg)}
    model.write_bytes(b"weights two")
    assert first.isdisjoint(g.match_id for g in build_schedule(cfg))
    assert file_hash("Mine(greedy=False)") == hashlib.sha256(b"weights two").hexdigest()

import json
import re
from dataclasses import replace

import numpy as np
import pytest

from beclone.engine.maps import load_map
from beclone.env.global_repr import GlobalRepresentation
from beclone.learn.demos import DatasetError, DemoConfig, load_dataset, read_manifest, record

HARVESTER = "beclone.learn.evaluate:CeilingHarvester"


def _record(tmp_path, **kw):
    opts = {"experts": (HARVESTER, "WorkerDefense"), "games": 2, "max_cycles": 300} | kw
    cfg = DemoConfig(out=str(tmp_path / "d"), **opts)
    return record(cfg)


def test_dataset_matches_manifest_and_masks(tmp_path):
    out = _record(tmp_path, next_obs=True)
    m = read_manifest(out)
    ds = load_dataset(out, GlobalRepresentation(4, 4).describe())
    assert len(ds) == m["samples"] == sum(m["samples_by_action_type"].values()) > 0
    assert m["representation"]["name"] == "global" and m["maps"] == ["4x4/baseTwoWorkersMaxResources4x4.xml"]
    assert set(m["expert_scores"]) == {f"4x4|{HARVESTER}", "4x4|WorkerDefense"}
    assert ds.obs.shape[1:] == (4, 4, 35) and ds.next_obs.shape == ds.obs.shape
    # every label is allowed by its own mask, component by component
    offsets = np.concatenate([[0], np.cumsum([4, 4, 4, 4])[:-1]])
    assert ds.masks[np.arange(len(ds))[:, None], ds.actions + offsets].all()
    # the expert's first commands: both workers harvest at cycle 0, the second seen with the first issued
    first = ds.actions[ds.time == 0]
    assert {tuple(a) for a in first if a[2] == 2} == {(1, 0, 2, 3), (0, 1, 2, 0)}
    assert any(not np.array_equal(ds.obs[i], ds.obs[0]) for i in np.flatnonzero(ds.time == 0))


def test_labels_decode_to_the_expert_command(tmp_path):
    out = _record(tmp_path, experts=(HARVESTER,), games=1)
    ds = load_dataset(out)
    gs = load_map("4x4/baseTwoWorkersMaxResources4x4.xml").new_game()
    rep = GlobalRepresentation(4, 4)
    decoded = {}
    for i in range(3):  # the three commands of cycle 0: the base waits, both workers harvest
        assert ds.time[i] == 0
        ((uid, action),) = rep.decode(gs, 0, ds.actions[i])
        assert uid == ds.unit[i]
        decoded[gs.unit(uid).type.name, str(action).split("(")[0]] = (
            decoded.get((gs.unit(uid).type.name, str(action).split("(")[0]), 0) + 1
        )
    assert decoded == {("Base", "wait"): 1, ("Worker", "harvest"): 2}


def test_type_and_unit_filters(tmp_path):
    out = _record(tmp_path, experts=("WorkerDefense",), keep_types=("move", "harvest", "return"), units="harvesters")
    m = read_manifest(out)
    assert m["samples_by_action_type"]["wait"] == 0 and m["samples_by_action_type"]["harvest"] > 0
    assert m["skipped"]["type_filtered"] > 0
    with pytest.raises(DatasetError, match="keep_types"):
        _record(tmp_path, keep_types=("fly",), force=True)


def test_damaged_or_foreign_datasets_are_refused(tmp_path):
    out = _record(tmp_path, experts=(HARVESTER,), games=1)
    with pytest.raises(DatasetError, match="already exists"):
        _record(tmp_path, experts=(HARVESTER,), games=1)
    with pytest.raises(DatasetError, match="representation"):
        load_dataset(out, GlobalRepresentation(6, 6).describe())
    manifest = json.loads((out / "manifest.json").read_text())
    manifest["samples"] += 1
    (out / "manifest.json").write_text(json.dumps(manifest))
    with pytest.raises(DatasetError, match="samples"):
        load_dataset(out)
    shard = out / manifest["shards"][0]["file"]
    shard.write_bytes(shard.read_bytes()[:-10] + b"0123456789")
    with pytest.raises(DatasetError, match="sha256"):
        load_dataset(out)
    with pytest.raises(DatasetError, match="no such folder"):
        load_dataset(tmp_path / "nothing")


class _Crash:
    def __init__(self):
        self.calls = 0

    def reset(self, player, view):
        pass

    def act(self, view):
        self.calls += 1
        if self.calls > 50:
            raise RuntimeError("interrupted")
        return []


def test_interrupted_recording_leaves_nothing(tmp_path, monkeypatch):
    import beclone.policy

    real = beclone.policy.make_policy
    monkeypatch.setattr(
        beclone.policy, "make_policy", lambda spec, **kw: _Crash() if spec == "crash" else real(spec, **kw)
    )
    with pytest.raises(DatasetError, match=r"expert's seat .*\(crash\).*interrupted"):
        record(DemoConfig(out=str(tmp_path / "d"), experts=("crash",), games=2))
    assert list(tmp_path.iterdir()) == []


def test_restricted_experts_play_only_the_learners_commands(tmp_path):
    out = _record(tmp_path, experts=(HARVESTER,), games=1, keep_types=("move", "harvest", "return"), restrict=True)
    m = read_manifest(out)
    assert m["restrict"] and m["skipped"]["not_played"] > 0 and "type_filtered" not in m["skipped"]
    ds = load_dataset(out)
    # the base at (1, 1) never got its waits, so it is idle, and selectable, in every recorded state
    assert ds.masks[:, 1].all() and ds.masks[:, 4 + 1].all()
    assert m["expert_scores"][f"4x4|{HARVESTER}"]["mean_returned"] > 0


def test_gridnet_samples_are_whole_cycles_of_commands(tmp_path):
    from beclone.env.gridnet import CELL_MASK, GridnetRepresentation
    from beclone.learn.demos import gridnet_loss_weights

    out = _record(tmp_path, experts=(HARVESTER,), games=2, representation="gridnet")
    m = read_manifest(out)
    rep = GridnetRepresentation(4, 4)
    ds = load_dataset(out, rep.describe())
    assert m["representation"]["name"] == "gridnet" and m["representation"]["version"] == rep.version
    assert ds.obs.shape[1:] == (4, 4, 27) and ds.actions.shape[1] == 16 * 7 and ds.masks.shape[1] == 16 * CELL_MASK
    assert len(ds) == m["samples"] > 0 and m["samples_by_action_type"]["harvest"] > 0
    assert set(m["samples_by_action_type"]) == {"none", "move", "harvest", "return", "produce", "attack"}
    # one sample per cycle at most, each a cycle in which the expert commanded a unit
    assert len(np.unique(np.stack([ds.game, ds.time]), axis=1)[0]) == len(ds)
    # cycle 0: the whole command of both workers (harvest) and the base (a wait: "none") in one vector
    gs = load_map("4x4/baseTwoWorkersMaxResources4x4.xml").new_game()
    commands = {gs.unit(uid).type.name + ":" + str(a).split("(")[0] for uid, a in rep.decode(gs, 0, ds.actions[0])}
    assert ds.time[0] == 0 and commands == {"Worker:harvest", "Base:wait"}
    # the loss counts the type of every cell with an own idle unit, and only the components its type reads
    w = gridnet_loss_weights(ds.actions, ds.masks, 16).reshape(len(ds), 16, 7)
    live = ds.masks.reshape(len(ds), 16, CELL_MASK).any(axis=2)
    assert np.array_equal(w[:, :, 0] > 0, live) and w[:, :, 2].sum() == (live & (ds.actions[:, ::7] == 2)).sum()
    assert w[:, :, 6].sum() == 0 and w.sum(axis=2).max() <= 3
    # every counted label is allowed by the sample's mask
    offsets = np.array([0, 6, 10, 14, 18, 22, 29])
    idx = ds.actions.reshape(len(ds), 16, 7) + offsets
    cells = ds.masks.reshape(len(ds), 16, CELL_MASK)
    allowed = np.take_along_axis(cells, idx, axis=2)
    assert allowed[w > 0].all()
    with pytest.raises(DatasetError, match="keep_types"):
        _record(tmp_path, representation="gridnet", keep_types=("move",), force=True)


def test_each_expert_plays_every_opponent(tmp_path):
    out = _record(tmp_path, experts=("WorkerRush",), opponents=("Idle", "WorkerDefense"), games=2, max_cycles=120)
    m = read_manifest(out)
    ds = load_dataset(out)
    assert m["opponents"] == ["Idle", "WorkerDefense"]
    assert set(m["expert_scores"]) == {"4x4|WorkerRush|vs Idle", "4x4|WorkerRush|vs WorkerDefense"}
    assert all(s["games"] == 2 for s in m["expert_scores"].values())
    assert set(np.unique(ds.game)) <= {0, 1, 2, 3} and len(np.unique(ds.game)) == 4


def test_no_opponent_is_refused(tmp_path):
    with pytest.raises(DatasetError, match="opponents"):
        _record(tmp_path, opponents=())


@pytest.mark.parametrize("representation", ["global", "gridnet"])
def test_the_expert_plays_from_both_seats(tmp_path, representation):
    out = _record(
        tmp_path, experts=("WorkerRush",), seats=(0, 1), games=1, max_cycles=150, representation=representation
    )
    m = read_manifest(out)
    ds = load_dataset(out)
    assert m["seats"] == [0, 1]
    assert set(m["expert_scores"]) == {"4x4|WorkerRush|seat 0", "4x4|WorkerRush|seat 1"}
    seat0, seat1 = (ds.obs[ds.game == g] for g in (0, 1))
    assert len(seat0) and len(seat1)
    # the first sample of each game is the same state seen from the other side: not the same observation
    assert not np.array_equal(seat0[0], seat1[0])
    # every label of the seat-1 game is allowed by its own mask
    assert ds.masks[ds.game == 1].any(axis=1).all()


def test_bad_seats_are_refused(tmp_path):
    with pytest.raises(DatasetError, match="seats"):
        _record(tmp_path, seats=(2,))


@pytest.mark.parametrize("representation", ["global", "gridnet"])
def test_a_driver_plays_while_the_expert_labels(tmp_path, representation):
    # DAgger: Idle drives, so nothing the expert asks for happens, but every cycle is labelled
    out = _record(
        tmp_path, experts=("WorkerRush",), driver="Idle", games=1, max_cycles=60, representation=representation
    )
    m = read_manifest(out)
    ds = load_dataset(out)
    assert m["driver"] == "Idle"
    assert m["expert_scores"]["4x4|WorkerRush"]["mean_harvested"] == 0  # the driver's game
    # the expert keeps asking for commands that never happen: it labels later cycles too,
    # while the board barely changes
    assert len(ds) >= 2 and ds.time.max() > ds.time.min()
    assert len({ds.obs[i].tobytes() for i in range(len(ds))}) <= 4


def _games(ds):
    return [b"".join(ds.obs[i].tobytes() for i in np.flatnonzero(ds.game == g)) for g in np.unique(ds.game)]


def test_a_greedy_driver_replays_the_game_a_greedy_evaluation_plays(tmp_path):
    from beclone.env.global_repr import GlobalRepresentation
    from beclone.learn.checkpoint import save_checkpoint
    from beclone.learn.model import build_network

    rep = GlobalRepresentation(4, 4)
    ckpt = save_checkpoint(
        tmp_path / "c.pt", build_network(rep.observation_shape, rep.action_nvec, "mlp", (16,)), rep.describe()
    )
    opts = dict(
        experts=("WorkerRush",), opponents=("WorkerRush",), games=3, max_cycles=120, driver=f"checkpoint:{ckpt}"
    )
    greedy = load_dataset(_record(tmp_path / "g", driver_greedy_games=2, **opts))
    sampled = load_dataset(_record(tmp_path / "s", **opts))
    assert read_manifest(tmp_path / "g" / "d")["driver_greedy_games"] == 2
    assert read_manifest(tmp_path / "s" / "d")["driver_greedy_games"] == 0
    g, s = _games(greedy), _games(sampled)
    # two deterministic bots and a greedy network: the same game twice, whatever the game seed
    assert g[0] == g[1] and g[2] != g[0]
    assert s[0] != s[1]  # sampling: other games
    with pytest.raises(DatasetError, match="driver_greedy_games"):
        _record(tmp_path / "x", experts=("WorkerRush",), driver_greedy_games=1)


def test_datasets_merge_with_games_kept_apart(tmp_path):
    from beclone.learn.demos import merge_datasets

    a = load_dataset(_record(tmp_path / "a", experts=("WorkerRush",), games=2, max_cycles=80))
    b = load_dataset(_record(tmp_path / "b", experts=("WorkerRush",), games=2, max_cycles=80, driver="Idle"))
    ab = merge_datasets(a, [b], ["b"])
    assert len(ab) == len(a) + len(b) and ab.manifest["samples"] == len(ab)
    assert set(np.unique(ab.game)) == {0, 1, 2, 3}
    g = load_dataset(_record(tmp_path / "g", experts=("WorkerRush",), games=1, max_cycles=40, representation="gridnet"))
    with pytest.raises(DatasetError, match="dataset g: recorded for representation name"):
        merge_datasets(a, [g], ["g"])


def test_a_dataset_is_reused_only_for_the_same_settings(tmp_path):
    from dataclasses import replace

    from beclone.learn.common import RunFolderError
    from beclone.learn.demos import ensure_dataset

    cfg = DemoConfig(out=str(tmp_path / "d"), experts=(HARVESTER,), games=1, max_cycles=200)
    out = ensure_dataset(cfg)
    stamp = (out / "manifest.json").stat().st_mtime_ns
    assert ensure_dataset(cfg) == out and (out / "manifest.json").stat().st_mtime_ns == stamp
    with pytest.raises(RunFolderError, match=r"games 1 there, 2 asked"):
        ensure_dataset(replace(cfg, games=2))
    assert read_manifest(out)["games_per_expert"] == 1
    ensure_dataset(replace(cfg, games=2, force=True))
    assert read_manifest(out)["games_per_expert"] == 2
    # a folder without a settings record is not taken for a dataset of these settings
    (out / "settings.json").unlink()
    with pytest.raises(RunFolderError, match="no settings.json"):
        ensure_dataset(replace(cfg, games=2))


def test_maps_of_several_sizes_give_one_dataset_per_size(tmp_path):
    from beclone.learn.demos import load_datasets

    cfg = DemoConfig(
        out=str(tmp_path / "d"),
        maps=("4x4", "NoWhereToRun9x8.xml"),
        experts=("WorkerRush",),
        opponents=("Idle",),
        games=1,
        max_cycles=60,
        representation="gridnet",
    )
    out = record(cfg)
    m = read_manifest(out)
    assert [b["board"] for b in m["boards"]] == ["4x4", "9x8"]  # 9 wide, 8 high
    assert m["shards"] == [] and m["samples"] == sum(b["samples"] for b in m["boards"])
    assert all(b["samples"] > 0 for b in m["boards"])
    assert m["representation"] == m["boards"][0]["representation"]  # the first map's size
    assert len(m["expert_scores"]) == 2
    parts = load_datasets(out)
    assert [p.obs.shape[1:3] for p in parts] == [(4, 4), (8, 9)]
    assert [len(p) for p in parts] == [b["samples"] for b in m["boards"]]
    assert read_manifest(out / "9x8")["maps"] == ["NoWhereToRun9x8.xml"]
    assert parts[1].masks.shape[1] == 72 * parts[0].masks.shape[1] // 16  # each size's own mask layout
    # one size's loader refuses the folder and says what to do
    with pytest.raises(DatasetError, match="load_datasets"):
        load_dataset(out)
    # a folder of one size loads as one dataset either way
    single = record(DemoConfig(**{**cfg.__dict__, "out": str(tmp_path / "s"), "maps": ("4x4",)}))
    assert len(load_datasets(single)) == 1 and len(load_datasets(single)[0]) == len(parts[0])


class TwoMovesPerUnit:
    """A bot that gives each idle mobile unit two commands in one cycle (as Mayari sometimes does), the later a move."""

    def __new__(cls, **kw):
        from beclone.engine.actions import MOVE
        from beclone.policy import Policy

        class _Bot(Policy):
            name = "TwoMovesPerUnit"
            acts_only_when_idle = True

            def act(self, view):
                out = []
                for u in view.idle_units():
                    legal = view.legal_actions(u)
                    moves = [a for a in legal if a.type == MOVE]
                    if moves and legal[0] != moves[-1]:
                        out += [(u.id, legal[0]), (u.id, moves[-1])]  # e.g. a harvest, then a move
                return out

        return _Bot(**kw)


@pytest.mark.parametrize("representation", ["global", "gridnet"])
def test_a_unit_given_two_commands_is_labelled_with_the_later(tmp_path, representation):
    from beclone.env.representations import make_representation
    from beclone.match import Match
    from beclone.policy import make_policy

    out = _record(
        tmp_path,
        experts=("tests.learn.test_demos:TwoMovesPerUnit",),
        games=1,
        max_cycles=3,
        representation=representation,
    )
    m = read_manifest(out)
    assert m["skipped"]["replaced"] > 0 and m["samples"] > 0
    ds = load_dataset(out)
    match = Match(load_map("4x4/baseTwoWorkersMaxResources4x4.xml"), [TwoMovesPerUnit(), make_policy("Idle")], seed=0)
    gs, given = match.gs, match.decide(0)
    assert len(given) == 4 and len(dict(given)) == 2  # two workers, two commands each
    rep = make_representation(representation, 4, 4)
    if representation == "gridnet":
        label = ds.actions[0].reshape(16, 7)
        for uid, later in dict(given).items():
            cell = rep.unit_cells(gs, 0, [gs.unit(uid)])[0]
            assert tuple(label[cell]) == tuple(rep.encode(gs, 0, uid, later).reshape(16, 7)[cell])
    else:
        # the first cycle's samples: one per worker, each its later move (the second seen with the first issued)
        first = ds.actions[ds.time == 0]
        assert len(first) == 2
        for (uid, later), got in zip(dict(given).items(), first):
            assert tuple(got)[2:] == tuple(rep.encode(gs, 0, uid, later))[2:]


def test_each_map_may_have_its_own_cycle_limit(tmp_path):
    from dataclasses import replace

    from beclone.learn.common import RunFolderError, read_settings
    from beclone.learn.demos import ensure_dataset

    maps = ("4x4/baseTwoWorkersMaxResources4x4.xml", "4x4/basesWorkers4x4.xml", "NoWhereToRun9x8.xml")
    cfg = DemoConfig(
        out=str(tmp_path / "d"),
        maps=maps,
        experts=(HARVESTER,),
        games=1,
        max_cycles=40,
        map_cycles=(40, 90, 70),
        representation="gridnet",
    )
    out = ensure_dataset(cfg)
    m = read_manifest(out)
    assert m["map_cycles"] == [40, 90, 70] and read_manifest(out / "4x4")["map_cycles"] == [40, 90]
    assert read_manifest(out / "9x8")["map_cycles"] == [70]
    four = load_dataset(out / "4x4")
    last = [int(four.time[four.game == g].max()) for g in (0, 1)]  # the harvester's last command in each game
    assert last[0] < 40 < last[1] < 90
    nine = load_dataset(out / "9x8")
    assert 40 < int(nine.time.max()) < 70
    # the limits are settings: a dataset of other limits is not taken for this one
    assert read_settings(out)["settings"]["map_cycles"] == [40, 90, 70]
    with pytest.raises(RunFolderError, match=r"map_cycles \[40, 90, 70\] there, \[40, 80, 70\] asked"):
        ensure_dataset(replace(cfg, map_cycles=(40, 80, 70)))
    # without limits of their own the settings are what they were before maps could have them
    plain = ensure_dataset(replace(cfg, out=str(tmp_path / "p"), map_cycles=()))
    assert "map_cycles" not in read_settings(plain)["settings"] and "map_cycles" not in read_manifest(plain)
    with pytest.raises(DatasetError, match="one positive cycle limit per map"):
        record(replace(cfg, out=str(tmp_path / "x"), map_cycles=(40, 90)))
    with pytest.raises(DatasetError, match="one positive cycle limit per map"):
        record(replace(cfg, out=str(tmp_path / "x"), map_cycles=(40, 0, 70)))


@pytest.mark.parametrize("representation", ["global", "gridnet"])
def test_games_may_open_with_random_play_that_is_not_recorded(tmp_path, representation):
    from dataclasses import replace

    from beclone.learn.common import read_settings
    from beclone.learn.demos import ensure_dataset

    cfg = DemoConfig(
        out=str(tmp_path / "o"),
        experts=("WorkerRush",),
        opponents=("WorkerRush",),
        games=2,
        max_cycles=150,
        opening=12,
        representation=representation,
    )
    opened = load_dataset(ensure_dataset(cfg))
    plain = load_dataset(ensure_dataset(replace(cfg, out=str(tmp_path / "p"), opening=0)))
    # nothing before the opening's end is the expert's; from there on it plays, from another start
    assert opened.time.min() >= 12 and plain.time.min() == 0
    g = _games(opened)
    assert g[0] != g[1]  # two deterministic bots, two openings: two games
    assert _games(plain)[0] == _games(plain)[1]  # without openings: one game twice
    assert read_manifest(tmp_path / "o")["opening"] == 12 and "opening" not in read_manifest(tmp_path / "p")
    assert read_settings(tmp_path / "o")["settings"]["opening"] == 12
    assert "opening" not in read_settings(tmp_path / "p")["settings"]  # as folders were before openings
    # a driver's game opens the same way: the expert labels from the opening's end on
    driven = load_dataset(ensure_dataset(replace(cfg, out=str(tmp_path / "d"), driver="Idle", games=1)))
    assert driven.time.min() >= 12
    for bad in (-1, True):
        with pytest.raises(DatasetError, match=r"field 'opening' is .*expected 0 or more cycles"):
            record(replace(cfg, out=str(tmp_path / "x"), opening=bad))


@pytest.mark.parametrize("representation", ["global", "gridnet"])
def test_only_won_games_may_be_kept(tmp_path, representation):
    # one game per opponent and seat: WorkerRush beats Idle in time, and not WorkerDefense
    kw = {
        "experts": ("WorkerRush",),
        "opponents": ("Idle", "WorkerDefense"),
        "seats": (0, 1),
        "games": 1,
        "max_cycles": 400,
        "representation": representation,
    }
    every = load_dataset(_record(tmp_path, **kw))
    m_every = read_manifest(tmp_path / "d")
    cfg = DemoConfig(out=str(tmp_path / "won"), keep_games="won", **kw)
    won_out = record(cfg)
    m = read_manifest(won_out)
    won = load_dataset(won_out)
    keys = list(m["expert_scores"])
    assert keys == list(m_every["expert_scores"]) and m["keep_games"] == "won"
    wins = [m["expert_scores"][k]["win_rate"] == 1.0 for k in keys]
    assert [m["expert_scores"][k]["games_kept"] for k in keys] == [int(w) for w in wins]
    assert 0 < sum(wins) < len(wins)
    # the games kept are the games won, sample for sample as the recording of every game has them
    assert set(np.unique(won.game)) == {g for g, w in enumerate(wins) if w}
    keep = np.isin(every.game, np.unique(won.game))
    assert m["samples"] == len(won) == int(keep.sum())
    assert np.array_equal(won.obs, every.obs[keep]) and np.array_equal(won.actions, every.actions[keep])
    # the counts describe the games kept: the sums over recordings of each won game alone
    by_type, skipped = {}, {}
    for i, (opp, seat) in enumerate((o, s) for o in kw["opponents"] for s in kw["seats"]):
        if wins[i]:
            one = {**kw, "opponents": (opp,), "seats": (seat,)}
            alone = read_manifest(record(DemoConfig(out=str(tmp_path / f"one{i}"), **one)))
            for total, part in ((by_type, alone["samples_by_action_type"]), (skipped, alone["skipped"])):
                for k, n in part.items():
                    total[k] = total.get(k, 0) + n
    assert m["samples_by_action_type"] == by_type and m["skipped"] == skipped
    assert m["samples_by_action_type"] != m_every["samples_by_action_type"]
    with pytest.raises(DatasetError, match="keep_games"):
        record(DemoConfig(out=str(tmp_path / "bad"), keep_games="lost", **kw))


def test_an_opponent_may_have_its_own_count_of_games(tmp_path):
    # RandomBiased gets 3 games (seeds 0 to 2) where Idle gets 1: the same samples as recording each alone
    kw = {"experts": ("WorkerRush",), "max_cycles": 200, "seats": (0, 1)}
    cfg = DemoConfig(
        out=str(tmp_path / "both"),
        opponents=("Idle", "RandomBiased"),
        games=1,
        opponent_games={"RandomBiased": 3},
        **kw,
    )
    both = record(cfg)
    m = read_manifest(both)
    assert m["opponent_games"] == {"RandomBiased": 3} and m["games_per_expert"] == 1
    assert {k: v["games"] for k, v in m["expert_scores"].items()} == {
        "4x4|WorkerRush|vs Idle|seat 0": 1,
        "4x4|WorkerRush|vs Idle|seat 1": 1,
        "4x4|WorkerRush|vs RandomBiased|seat 0": 3,
        "4x4|WorkerRush|vs RandomBiased|seat 1": 3,
    }
    idle = record(DemoConfig(out=str(tmp_path / "idle"), opponents=("Idle",), games=1, **kw))
    rb = record(DemoConfig(out=str(tmp_path / "rb"), opponents=("RandomBiased",), games=3, **kw))
    whole, parts = load_dataset(both), [load_dataset(idle), load_dataset(rb)]
    assert "opponent_games" not in read_manifest(rb)
    assert m["samples"] == sum(len(p) for p in parts) == len(whole)
    assert np.array_equal(whole.obs, np.concatenate([p.obs for p in parts]))
    assert np.array_equal(whole.actions, np.concatenate([p.actions for p in parts]))
    for bad, message in (
        ({"Mayari": 2}, "field 'opponent_games' names 'Mayari', which is not one of the opponents"),
        ({"RandomBiased": 0}, "field 'opponent_games' gives 'RandomBiased' 0 games, expected 1 or more"),
        ({"RandomBiased": True}, "expected 1 or more"),
    ):
        with pytest.raises(DatasetError, match=re.escape(message)):
            record(replace(cfg, out=str(tmp_path / "bad"), opponent_games=bad))
        assert not (tmp_path / "bad").exists()

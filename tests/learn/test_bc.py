import csv
from dataclasses import replace

import pytest
import torch

from beclone.learn.bc import BCConfig, run
from beclone.learn.checkpoint import load_model, read_checkpoint
from beclone.learn.common import RunFolderError
from beclone.learn.demos import DatasetError, DemoConfig, read_manifest, record

KEEP = ("move", "harvest", "return")


@pytest.fixture(scope="module")
def datasets(tmp_path_factory):
    root = tmp_path_factory.mktemp("bc")
    common = dict(
        maps=("6x6",),
        experts=("WorkerDefense", "beclone.learn.evaluate:CeilingHarvester"),
        max_cycles=600,
        keep_types=KEEP,
        units="harvesters",
        next_obs=True,
    )
    # exploration data for the inverse-dynamics model (Torabi et al.): a random bot plus two harvesters
    explore = common | {"experts": ("RandomBiased", "WorkerDefense", "beclone.learn.evaluate:CeilingHarvester")}
    train = record(DemoConfig(out=str(root / "train"), games=12, seed=0, **explore))
    # another expert's games: states the inverse-dynamics model was not trained on
    other = record(DemoConfig(out=str(root / "other"), games=3, seed=50, **(common | {"experts": ("WorkerRush",)})))
    only_states = record(DemoConfig(out=str(root / "states"), games=1, seed=70, state_only=True, **common))
    single = record(DemoConfig(out=str(root / "single"), games=3, seed=0, **(common | {"experts": ("WorkerDefense",)})))
    return root, train, other, only_states, single


def test_bc_learns_the_expert_and_logs_each_epoch(datasets):
    root, _, _, _, train = datasets
    s = run(
        BCConfig(
            data=str(train), out=str(root / "run"), epochs=60, hidden=(64, 64), lr=3e-3, patience=60, batch_size=16
        )
    )
    assert s["best"]["val_acc"] > 0.9
    rows = list(csv.DictReader(open(root / "run" / "metrics.csv")))
    assert len(rows) == 60 and {"val_acc_x", "val_acc_y", "val_acc_action", "val_acc_parameter"} <= set(rows[0])
    model, payload = load_model(root / "run" / "final.pt")
    assert payload["representation"]["observation_shape"] == [6, 6, 35]
    assert read_checkpoint(root / "run" / "checkpoints" / "last.pt")["meta"]["epoch"] == 60
    # the same settings again: the finished run is the answer; other settings are refused, or redone with force
    cfg = BCConfig(
        data=str(train), out=str(root / "run"), epochs=60, hidden=(64, 64), lr=3e-3, patience=60, batch_size=16
    )
    assert run(cfg) == s
    with pytest.raises(RunFolderError, match="epochs 60 there, 62 asked"):
        run(replace(cfg, epochs=62))
    assert len(list(csv.DictReader(open(root / "run" / "metrics.csv")))) == 60
    s2 = run(replace(cfg, epochs=2, force=True))
    rows = list(csv.DictReader(open(root / "run" / "metrics.csv")))
    assert [int(r["epoch"]) for r in rows] == [1, 2] and s2["best"]["epoch"] <= 2


def test_a_bc_run_on_another_dataset_is_refused(datasets, tmp_path):
    root, data, other, _, train = datasets
    cfg = BCConfig(data=str(train), out=str(tmp_path / "run"), epochs=1, hidden=(8,))
    run(cfg)
    with pytest.raises(RunFolderError, match=r"data \(file content\)"):
        run(replace(cfg, data=str(data)))


def test_inverse_dynamics_recovers_expert_actions(datasets):
    root, train, other, only_states, _ = datasets
    s = run(
        BCConfig(
            data=str(other),
            out=str(root / "idm"),
            epochs=2,
            idm_epochs=80,
            hidden=(128,),
            lr=3e-3,
            batch_size=32,
            inverse_dynamics=True,
            idm_data=str(train),
            patience=15,
        )
    )
    # labels inferred from (state, next state) on another expert's games, never seen in training
    assert s["idm"]["recovered_actions"] >= 0.85
    assert s["idm"]["recovered_by_component"]["action"] == 1.0
    assert s["idm"]["best_epoch"]["val_acc"] > 0.9  # held-out games of the exploration data
    s = run(
        BCConfig(
            data=str(only_states),
            out=str(root / "idm2"),
            epochs=2,
            idm_epochs=5,
            hidden=(32,),
            inverse_dynamics=True,
            idm_data=str(train),
        )
    )
    assert "recovered_actions" not in s["idm"] and s["samples"] > 0
    with pytest.raises(DatasetError, match="no action labels"):
        run(BCConfig(data=str(only_states), out=str(root / "bad"), epochs=1))


def test_extra_datasets_are_trained_on_together(datasets):
    root, train, other, _, single = datasets
    s = run(BCConfig(data=str(single), extra_data=(str(other),), out=str(root / "agg"), epochs=1, hidden=(8,)))
    assert s["samples"] == read_manifest(single)["samples"] + read_manifest(other)["samples"]
    assert s["extra_data"] == [str(other)]
    with pytest.raises(DatasetError, match="missing"):
        run(BCConfig(data=str(single), extra_data=(str(root / "missing"),), out=str(root / "agg2"), epochs=1))


def _worker_rush_grid_demos(out, games: int, max_cycles: int, **repr_options):
    """WorkerRush against Idle on 4x4, recorded in the GridNet layout (with ``repr_options``)."""
    return record(
        DemoConfig(
            out=str(out),
            maps=("4x4",),
            experts=("WorkerRush",),
            opponents=("Idle",),
            games=games,
            max_cycles=max_cycles,
            representation="gridnet",
            **({"repr_options": repr_options} if repr_options else {}),
        )
    )


def test_a_fully_convolutional_gridnet_clone_learns_and_plays(tmp_path):
    from beclone.match import play_match
    from beclone.policy import make_policy

    data = _worker_rush_grid_demos(tmp_path / "d", games=4, max_cycles=150)
    s = run(
        BCConfig(
            data=str(data), out=str(tmp_path / "bc"), epochs=25, encoder="fcn", hidden=(16,), lr=3e-3, batch_size=16
        )
    )
    assert s["best"]["val_acc"] > 0.8
    model, _ = load_model(tmp_path / "bc" / "final.pt")
    assert model.config.encoder == "fcn"
    r = play_match(
        "4x4/baseTwoWorkersMaxResources4x4.xml",
        make_policy(f"checkpoint:{tmp_path / 'bc' / 'final.pt'}", greedy=True),
        make_policy("Idle"),
        max_cycles=150,
    )
    assert r.players[0].decisions > 0 and r.fault == ""


def test_a_killed_bc_run_resumes_to_the_same_weights_as_an_uninterrupted_one(datasets, monkeypatch):
    import torch

    import beclone.learn.bc as bc

    root, _, _, _, train = datasets
    opts = dict(data=str(train), epochs=8, hidden=(32,), lr=3e-3, patience=2, batch_size=16)
    ref = run(BCConfig(out=str(root / "whole"), **opts))
    # the same run, killed after its third epoch
    real = bc.save_checkpoint
    calls = {"n": 0}

    def dying(path, *a, **kw):
        real(path, *a, **kw)
        if str(path).endswith("last.pt"):
            calls["n"] += 1
            if calls["n"] == 3:
                raise KeyboardInterrupt

    monkeypatch.setattr(bc, "save_checkpoint", dying)
    with pytest.raises(KeyboardInterrupt):
        run(BCConfig(out=str(root / "killed"), **opts))
    monkeypatch.setattr(bc, "save_checkpoint", real)
    again = run(BCConfig(out=str(root / "killed"), **opts))
    assert again["best"] == {**ref["best"], "seconds": again["best"]["seconds"]}
    a, _ = load_model(root / "whole" / "final.pt")
    b, _ = load_model(root / "killed" / "final.pt")
    assert all(torch.equal(x, y) for x, y in zip(a.state_dict().values(), b.state_dict().values()))
    whole = [r["val_loss"] for r in csv.DictReader(open(root / "whole" / "metrics.csv"))]
    killed = [r["val_loss"] for r in csv.DictReader(open(root / "killed" / "metrics.csv"))]
    assert killed == whole


@pytest.fixture(scope="module")
def two_sizes(tmp_path_factory):
    root = tmp_path_factory.mktemp("sizes")
    return record(
        DemoConfig(
            out=str(root / "d"),
            maps=("4x4", "NoWhereToRun9x8.xml"),
            experts=("WorkerRush",),
            opponents=("Idle",),
            games=2,
            max_cycles=80,
            representation="gridnet",
        )
    )


def test_a_clone_trains_on_boards_of_several_sizes(two_sizes, tmp_path):
    from beclone.match import play_match
    from beclone.policy import make_policy

    m = read_manifest(two_sizes)
    s = run(BCConfig(data=str(two_sizes), out=str(tmp_path / "bc"), epochs=2, encoder="fcn", hidden=(8,)))
    assert s["samples"] == m["samples"]
    assert set(s["boards"]) == {"4x4", "9x8"}
    for b in m["boards"]:
        got = s["boards"][b["board"]]
        assert got["samples"] == b["samples"] and got["train"] > 0 and got["val_loss"] is not None
    rows = list(csv.DictReader(open(tmp_path / "bc" / "metrics.csv")))
    assert [int(r["epoch"]) for r in rows] == [1, 2]
    # the checkpoint describes the first map's board and plays both sizes
    ckpt = read_checkpoint(tmp_path / "bc" / "final.pt")
    assert ckpt["representation"]["observation_shape"][:2] == [4, 4]
    for board in ("4x4/baseTwoWorkersMaxResources4x4.xml", "NoWhereToRun9x8.xml"):
        r = play_match(board, make_policy(f"checkpoint:{s['checkpoint']}"), make_policy("Idle"), max_cycles=30)
        assert r.fault == "" and r.players[0].decisions > 0


def test_several_sizes_without_the_fcn_encoder_are_refused(two_sizes, tmp_path):
    from beclone.config import ConfigError

    with pytest.raises(ConfigError, match=r"several sizes \(4x4, 9x8\).*'conv'.*fcn"):
        run(BCConfig(data=str(two_sizes), out=str(tmp_path / "bc"), epochs=1, encoder="conv"))
    assert not (tmp_path / "bc").exists()


def test_an_update_draws_batches_of_one_size_from_every_size(two_sizes, tmp_path, monkeypatch):
    import beclone.learn.bc as bc

    shapes = []
    real = bc.MaskedCategorical

    def spy(logits, nvec, masks=None):
        if torch.is_grad_enabled():  # a training batch, not an evaluation
            shapes.append(len(nvec))
        return real(logits, nvec, masks)

    monkeypatch.setattr(bc, "MaskedCategorical", spy)
    run(BCConfig(data=str(two_sizes), out=str(tmp_path / "bc"), epochs=1, encoder="fcn", hidden=(8,), batch_size=4))
    # every batch is of one size (its nvec is that board's), and both sizes were trained on
    assert set(shapes) == {16 * 7, 72 * 7}


def test_type_balance_weighs_rare_action_types_up():
    import numpy as np

    from beclone.learn.datasets import balance_loss_weights, gridnet_loss_weights

    # 2 samples of 2 cells: three labelled cells wait (type 0), one produces (type 4); cell 1 of sample 1 is empty
    acts = np.zeros((2, 14), np.int16)
    acts[0, 7] = 4
    masks = np.zeros((2, 2 * 78), bool)
    masks[0, [0, 78]] = True
    masks[1, 0] = True
    base = gridnet_loss_weights(acts, masks, 2)
    assert balance_loss_weights(base, acts, 2, 0.0) is base
    full = balance_loss_weights(base, acts, 2, 1.0).reshape(2, 2, 7)
    # every type the same total weight (waits 3 cells, produce 1), the mean over the 3 labelled cells 1
    assert full[0, 0, 0] * 2 == pytest.approx(full[0, 1, 0]) and full[0, 0, 0] + full[0, 1, 0] + full[1, 0, 0] == 3
    assert full[0, 1, 4] == full[0, 1, 0] and full[0, 1, 5] == full[0, 1, 0]  # the produce's direction and type too
    assert full[1, 1].sum() == 0 and full[0, 0, 1:].sum() == 0  # unlabelled components stay out
    half = balance_loss_weights(base, acts, 2, 0.5).reshape(2, 2, 7)
    assert full[0, 0, 0] < half[0, 0, 0] < 1 < half[0, 1, 0] < full[0, 1, 0]


def test_type_balance_is_checked_and_left_out_of_the_settings_at_zero(tmp_path):
    from beclone.config import ConfigError
    from beclone.learn.common import read_settings

    data = _worker_rush_grid_demos(tmp_path / "d", games=2, max_cycles=60)
    common = dict(data=str(data), epochs=1, encoder="fcn", hidden=(8,))
    with pytest.raises(ConfigError, match=r"field 'type_balance' is -1.0, expected a number >= 0"):
        run(BCConfig(out=str(tmp_path / "bad"), type_balance=-1.0, **common))
    plain = run(BCConfig(out=str(tmp_path / "plain"), **common))
    balanced = run(BCConfig(out=str(tmp_path / "balanced"), type_balance=0.5, **common))
    assert "type_balance" not in read_settings(tmp_path / "plain")["settings"]
    assert read_settings(tmp_path / "balanced")["settings"]["type_balance"] == 0.5
    # the same data, seed and network: only the weights of the loss differ
    assert plain["best"]["train_loss"] != balanced["best"]["train_loss"]


def test_a_clone_of_money_plane_observations_plays_with_them(tmp_path):
    from beclone.match import play_match
    from beclone.policy import make_policy

    data = _worker_rush_grid_demos(tmp_path / "d", games=2, max_cycles=80, money=True)
    assert read_manifest(data)["representation"]["observation_shape"] == [4, 4, 39]
    run(BCConfig(data=str(data), out=str(tmp_path / "bc"), epochs=1, encoder="fcn", hidden=(8,)))
    policy = make_policy(f"checkpoint:{tmp_path / 'bc' / 'final.pt'}", greedy=True)
    r = play_match("4x4/baseTwoWorkersMaxResources4x4.xml", policy, make_policy("Idle"), max_cycles=60)
    assert r.fault == "" and r.players[0].decisions > 0
    # the policy rebuilt the representation from the checkpoint, money planes and all
    assert policy._rep.money and policy._rep.observation_shape == (4, 4, 39)

import pytest

from beclone.env.global_repr import GlobalRepresentation
from beclone.learn.checkpoint import save_checkpoint
from beclone.learn.model import build_network
from beclone.match import play_match
from beclone.policy import PolicyError, make_policy


@pytest.fixture
def ckpt(tmp_path):
    rep = GlobalRepresentation(4, 4)
    net = build_network(rep.observation_shape, rep.action_nvec, "mlp", (16,))
    return save_checkpoint(tmp_path / "c.pt", net, rep.describe())


def test_checkpoint_plays_a_match(ckpt):
    p = make_policy(f"checkpoint:{ckpt}")
    r = play_match("4x4/baseTwoWorkersMaxResources4x4.xml", p, make_policy("Idle"), max_cycles=200, seed=3)
    assert r.reason == "time_limit" and r.players[0].decisions > 0 and r.fault == ""
    again = play_match(
        "4x4/baseTwoWorkersMaxResources4x4.xml",
        make_policy(f"checkpoint:{ckpt}"),
        make_policy("Idle"),
        max_cycles=200,
        seed=3,
    )
    a, b = again.players[0], r.players[0]  # the same game seed gives the same sampled actions
    assert (a.harvested, a.returned, a.illegal, a.decisions) == (b.harvested, b.returned, b.illegal, b.decisions)


def test_wrong_board_or_file_is_a_policy_error(ckpt, tmp_path):
    r = play_match(
        "8x8/baseTwoWorkersMaxResources8x8.xml", make_policy(f"checkpoint:{ckpt}"), make_policy("Idle"), max_cycles=10
    )
    assert r.reason == "crash" and "4x4" in r.fault
    (tmp_path / "junk.pt").write_text("junk")
    with pytest.raises(PolicyError, match="junk.pt"):
        make_policy(f"checkpoint:{tmp_path / 'junk.pt'}")


def _gridnet_ckpt(tmp_path, encoder, name):
    import torch

    from beclone.env.gridnet import GridnetRepresentation

    torch.manual_seed(0)
    rep = GridnetRepresentation(8, 8, rotate=True)
    net = build_network(rep.observation_shape, rep.action_nvec, encoder, (16,) if encoder == "fcn" else (32,))
    return save_checkpoint(tmp_path / name, net, rep.describe())


def test_a_fully_convolutional_network_plays_boards_of_any_size(tmp_path):
    fcn = _gridnet_ckpt(tmp_path, "fcn", "fcn.pt")
    for game_map in ("8x8/basesWorkers8x8A.xml", "NoWhereToRun9x8.xml", "16x16/basesWorkers16x16.xml"):
        games = [
            play_match(game_map, make_policy(f"checkpoint:{fcn}", greedy=g), make_policy("WorkerRush"), max_cycles=150)
            for g in (False, True)
        ]
        for r in games:
            assert r.fault == "" and r.reason in ("time_limit", "win") and r.players[0].decisions > 0, (game_map, r)
    # a network with a dense layer reads one board size: another map is one clear error naming both sizes
    conv = _gridnet_ckpt(tmp_path, "conv", "conv.pt")
    r = play_match("NoWhereToRun9x8.xml", make_policy(f"checkpoint:{conv}"), make_policy("Idle"), max_cycles=10)
    assert r.reason == "crash" and "trained on 8x8 boards, cannot play a 9x8 map" in r.fault
    assert "the fcn encoder reads any" in r.fault

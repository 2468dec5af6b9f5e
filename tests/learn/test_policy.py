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

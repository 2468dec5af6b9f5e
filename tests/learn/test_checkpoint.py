import pytest
import torch

from beclone.learn.checkpoint import CheckpointError, check_representation, load_model, save_checkpoint
from beclone.learn.model import build_network

REP = {"name": "global", "version": 1, "observation_shape": [4, 4, 35], "action_nvec": [4, 4, 4, 4]}


def _net():
    torch.manual_seed(0)
    return build_network((4, 4, 35), (4, 4, 4, 4), "mlp", (16, 16))


def test_roundtrip_and_weights_only(tmp_path):
    net = _net()
    p = save_checkpoint(tmp_path / "c.pt", net, REP, meta={"step": 3})
    raw = torch.load(p, weights_only=True)
    assert raw["meta"]["step"] == 3 and raw["representation"] == REP
    model, payload = load_model(p, REP)
    x = torch.rand(2, 4, 4, 35)
    assert torch.allclose(model(x)[0], net(x)[0])
    assert [f.name for f in tmp_path.iterdir()] == ["c.pt"]  # no temporary file left


def test_corrupt_and_foreign_files_are_refused(tmp_path):
    bad = tmp_path / "bad.pt"
    bad.write_bytes(b"not a checkpoint")
    with pytest.raises(CheckpointError, match="cannot be read"):
        load_model(bad)
    other = tmp_path / "other.pt"
    torch.save({"weights": torch.zeros(2)}, other)
    with pytest.raises(CheckpointError, match="'format'"):
        load_model(other)
    with pytest.raises(CheckpointError, match="no such file"):
        load_model(tmp_path / "missing.pt")
    p = save_checkpoint(tmp_path / "t.pt", _net(), REP)
    p.write_bytes(p.read_bytes()[:200])
    with pytest.raises(CheckpointError, match="truncated or damaged"):
        load_model(p)


class Pickled:
    pass


def test_torchs_advice_to_unpickle_untrusted_files_is_not_passed_on(tmp_path):
    p = tmp_path / "pickle.pt"
    torch.save({"format": "beclone-checkpoint", "obj": Pickled()}, p)
    with pytest.raises(CheckpointError) as err:
        load_model(p)
    text = str(err.value)
    assert "not a BeClone checkpoint" in text and "Pickled" in text
    assert "weights_only" not in text and "trust" not in text and "\n" not in text


def test_mismatched_weights_and_representation(tmp_path):
    p = save_checkpoint(tmp_path / "c.pt", _net(), REP)
    payload = torch.load(p, weights_only=True)
    payload["net"]["hidden"] = [8, 8]
    torch.save(payload, tmp_path / "m.pt")
    with pytest.raises(CheckpointError, match="state_dict"):
        load_model(tmp_path / "m.pt")
    with pytest.raises(CheckpointError, match="observation_shape"):
        load_model(p, REP | {"observation_shape": [6, 6, 35]})
    with pytest.raises(CheckpointError, match="name"):
        check_representation(REP, REP | {"name": "gridnet"}, "here")

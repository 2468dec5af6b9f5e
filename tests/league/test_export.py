"""`beclone league export`: a finished league's champion becomes a packaged agent folder."""

import json
import shutil

import pytest
import torch

from beclone.cli import main
from beclone.league.export import ExportError, export_agent
from beclone.match import play_match
from beclone.policy import make_policy


@pytest.fixture
def league(tiny_league):
    return tiny_league


def test_export_writes_weights_plan_and_manifest(league, tmp_path):
    from beclone.trained import agent_class, find_agents

    folder = export_agent(league, "Tiny-4x4", "0123abc", out=tmp_path)
    assert folder == tmp_path / "Tiny-4x4"
    assert sorted(p.name for p in folder.iterdir()) == ["agent.json", "model.pt", "plan.toml"]
    man = json.loads((folder / "agent.json").read_text())
    assert man["name"] == "Tiny-4x4" and man["member"] == "bc" and man["chosen_by"] == "champion"
    assert man["commit"] == "0123abc" and man["maps"] == ["4x4/baseTwoWorkersMaxResources4x4.xml"]
    assert man["max_cycles"] == 60 and man["league"]["stage"] == "done" and man["greedy"] is True
    assert man["league_evaluation"]["vs_scripted"]["Idle"] == {"w": 0, "d": 2, "l": 0}
    assert (folder / "plan.toml").read_text() == (league / "plan.toml").read_text()
    # the weights load without pickled classes, carry no optimizer state and equal the league's
    # rounded to float16 (the default precision)
    payload = torch.load(folder / "model.pt", map_location="cpu", weights_only=True)
    assert "optimizer" not in payload and payload["meta"]["agent"] == "Tiny-4x4"
    assert man["weights_dtype"] == "float16" and payload["meta"]["weights_dtype"] == "float16"
    league_ckpt = torch.load(league / "bc" / "final.pt", map_location="cpu", weights_only=True)
    assert set(payload["state_dict"]) == set(league_ckpt["state_dict"])
    assert all(payload["state_dict"][k].dtype == torch.float16 for k in league_ckpt["state_dict"])
    assert all(torch.equal(payload["state_dict"][k], v.half()) for k, v in league_ckpt["state_dict"].items())
    # float32 keeps the league's weights bit for bit, in about twice the bytes
    full = export_agent(league, "Tiny-4x4-f32", "0123abc", out=tmp_path, precision="float32")
    full_sd = torch.load(full / "model.pt", map_location="cpu", weights_only=True)["state_dict"]
    assert all(torch.equal(full_sd[k], v) for k, v in league_ckpt["state_dict"].items())
    assert (full / "model.pt").stat().st_size > 1.5 * (folder / "model.pt").stat().st_size
    shutil.rmtree(full)
    with pytest.raises(ExportError, match="--precision 'int8': expected one of float16, float32"):
        export_agent(league, "Tiny-4x4", "0123abc", out=tmp_path, precision="int8")
    import hashlib

    assert man["model_sha256"] == hashlib.sha256((folder / "model.pt").read_bytes()).hexdigest()
    # the folder is an agent: found by name, played greedily by default, the same game for the same seed
    assert find_agents(tmp_path) == {"Tiny-4x4": folder}
    cls = agent_class("Tiny-4x4", str(tmp_path))
    agent = cls()
    assert agent.greedy and agent.name == "Tiny-4x4"
    games = [play_match(man["maps"][0], cls(), make_policy("Idle"), max_cycles=60, seed=s) for s in (1, 1)]
    assert games[0].fault == "" and games[0].players[0].harvested > 0
    assert _game(games[0]) == _game(games[1])


def _game(r):
    """A result without its decision times."""
    d = r.to_dict()
    for p in d["players"]:
        for k in ("mean_decision_ms", "max_decision_ms"):
            p.pop(k)
    return d


def test_weights_that_do_not_match_the_manifest_are_refused(league, tmp_path):
    from beclone.policy import PolicyError
    from beclone.trained import agent_class

    folder = export_agent(league, "Tiny-4x4", "0123abc", out=tmp_path)
    man = json.loads((folder / "agent.json").read_text())
    man["model_sha256"] = "0" * 64
    (folder / "agent.json").write_text(json.dumps(man))
    with pytest.raises(PolicyError, match="does not match field 'model_sha256'"):
        agent_class("Tiny-4x4", str(tmp_path))()


def test_cli_export_replaces_a_folder_whole(league, tmp_path, capsys):
    args = ["league", "export", str(league), "--name", "Tiny-4x4", "--commit", "89abcdef", "--out", str(tmp_path)]
    assert main(args) == 0
    folder = tmp_path / "Tiny-4x4"
    assert capsys.readouterr().out.strip() == str(folder)
    (folder / "evaluation.txt").write_text("measured on other weights\n")
    assert main([*args, "--member", "bc", "--summary", "A tiny clone."]) == 0
    assert not (folder / "evaluation.txt").exists()  # an old evaluation never sits beside new weights
    man = json.loads((folder / "agent.json").read_text())
    assert man["summary"] == "A tiny clone." and man["chosen_by"] == "named" and man["commit"] == "89abcdef"
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]  # no temporary folder left


@pytest.mark.parametrize(
    "change,needle",
    [
        ({"name": "9lives"}, "--name '9lives': expected letters"),
        ({"commit": "HEAD"}, "--commit 'HEAD': expected the hexadecimal commit"),
        ({"member": "Idle"}, "a scripted member has no network"),
        ({"member": "main-g9"}, "--member 'main-g9': not a member"),
    ],
)
def test_bad_exports_are_one_clear_error(league, tmp_path, change, needle):
    kw = {"name": "Tiny-4x4", "commit": "0123abc", "member": "champion", **change}
    with pytest.raises(ExportError, match=needle.replace("(", r"\(")):
        export_agent(league, kw["name"], kw["commit"], out=tmp_path, member=kw["member"])
    assert not (tmp_path / kw["name"]).exists()


def test_an_unfinished_league_does_not_export(league, tmp_path, capsys):
    copy = tmp_path / "L"
    shutil.copytree(league, copy)
    state = json.loads((copy / "league.json").read_text())
    state["stage"] = "train"
    (copy / "league.json").write_text(json.dumps(state))
    code = main(["league", "export", str(copy), "--name", "X", "--commit", "0123abc", "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err.strip()
    assert code == 2 and "\n" not in err and "at stage 'train'; only a finished league (done) exports" in err
    assert main(["league", "export", str(tmp_path / "nowhere"), "--name", "X", "--commit", "0123abc"]) == 2
    assert "not a league folder" in capsys.readouterr().err

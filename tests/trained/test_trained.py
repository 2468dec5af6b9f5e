"""The packaged agents: found by their manifests, registered by name without importing torch, checked on load."""

import json
import subprocess
import sys

import pytest

import beclone.trained as trained
from beclone.trained import AgentError, agent_class, class_name, find_agents, read_manifest

SHIPPED = sorted(trained.find_agents())


def _agent(root, name="Mini-8x8", change=None):
    from beclone.env.global_repr import GlobalRepresentation
    from beclone.learn.checkpoint import save_checkpoint
    from beclone.learn.model import build_network
    from beclone.trained.policy import file_sha256

    folder = root / name
    rep = GlobalRepresentation(8, 8)
    net = build_network(rep.observation_shape, rep.action_nvec, "mlp", (8,))
    save_checkpoint(folder / "model.pt", net, rep.describe())
    man = {
        "format": "beclone-agent",
        "format_version": 1,
        "name": name,
        "summary": "A small untrained network.",
        "maps": ["8x8/basesWorkers8x8.xml"],
        "model_sha256": file_sha256(folder / "model.pt"),
        **(change or {}),
    }
    (folder / "agent.json").write_text(json.dumps(man))
    return folder


def test_agents_are_found_by_manifest_and_play_by_class(tmp_path):
    from beclone.match import play_match
    from beclone.policy import make_policy

    folder = _agent(tmp_path)
    (tmp_path / "not-an-agent").mkdir()
    assert find_agents(tmp_path) == {"Mini-8x8": folder}
    cls = agent_class("Mini-8x8", str(tmp_path))
    assert cls.__name__ == class_name("Mini-8x8") == "Mini_8x8" and cls.__doc__ == "A small untrained network."
    p = cls()
    assert p.greedy and not cls(greedy=False).greedy and p.name == "Mini-8x8"
    r = play_match("8x8/basesWorkers8x8.xml", p, make_policy("Idle"), max_cycles=50)
    assert r.fault == "" and r.players[0].name == "Mini-8x8"


@pytest.mark.parametrize(
    "change,needle",
    [
        ({"format": "other"}, "field 'format' should be 'beclone-agent'"),
        ({"format_version": 9}, "field 'format_version' is 9, expected 1"),
        ({"name": "Other-8x8"}, "field 'name' is 'Other-8x8' but the folder is named 'Mini-8x8'"),
        ({"name": "8x8 bot"}, "field 'name' should be letters"),
    ],
)
def test_a_bad_manifest_is_one_clear_error(tmp_path, change, needle):
    folder = _agent(tmp_path, change=change)
    with pytest.raises(AgentError, match=needle):
        read_manifest(folder)


def test_missing_or_broken_manifests_and_unknown_agents(tmp_path):
    with pytest.raises(AgentError, match="agent.json: no such file"):
        read_manifest(tmp_path)
    (tmp_path / "agent.json").write_text("{nope")
    with pytest.raises(AgentError, match="not valid JSON"):
        read_manifest(tmp_path)
    with pytest.raises(AgentError, match="no agent under .* named 'Nobody'"):
        agent_class("Nobody", str(tmp_path))
    with pytest.raises(AttributeError):
        trained.NoSuchAgentClass  # noqa: B018


def test_the_base_class_is_not_an_agent():
    from beclone.policy import PolicyError
    from beclone.trained.policy import TrainedAgent

    with pytest.raises(PolicyError, match="play one of them by name"):
        TrainedAgent()


def test_listing_the_agents_imports_no_torch():
    code = (
        "import sys; from beclone.policy import registered, make_policy; names = registered(); "
        "make_policy('WorkerRush'); assert 'torch' not in sys.modules, 'torch imported'; print(len(names))"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr


@pytest.mark.parametrize("name", SHIPPED)
def test_every_shipped_agent_has_its_plan_weights_and_measured_evaluation(name):
    import torch

    from beclone.league.plan import load_plan
    from beclone.match import play_match
    from beclone.policy import make_policy, registered
    from beclone.trained.policy import file_sha256

    folder = trained.agent_folder(name)
    man = read_manifest(folder)
    assert name in registered() and len(man["commit"]) >= 7
    assert file_sha256(folder / "model.pt") == man["model_sha256"]
    payload = torch.load(folder / "model.pt", map_location="cpu", weights_only=True)
    assert "optimizer" not in payload
    plan = load_plan(folder / "plan.toml")
    assert list(plan.league.maps) == man["maps"]
    text = (folder / "evaluation.txt").read_text()
    assert text.startswith(f"$ python benchmarks/agent.py {name} ")
    assert f"weights model.pt sha256 {man['model_sha256']}" in text  # measured on these very weights
    assert "## greedy:" in text and "## sampled:" in text and "distinct" in text
    # one table per mode and map group (the maps it trained on, and those it never saw when the plan names any)
    groups = [line for line in text.splitlines() if line.startswith("### ")]
    assert sum(g.startswith("### maps it trained on: ") for g in groups) == 2
    assert len(groups) == 2 * (1 + bool(plan.evaluation.unseen_maps))
    for bot in plan.pool.scripted:
        label = bot.replace(" ", "")  # a spec's spaces are dropped in the tables (benchmarks/agent.py's bot_label)
        assert sum(line.split()[:2] == [label, "both"] for line in text.splitlines()) == len(groups), bot
    r = play_match(man["maps"][0], make_policy(name), make_policy("WorkerRush"), max_cycles=man["max_cycles"])
    assert r.fault == ""


def test_a_shipped_evaluation_made_with_records_is_rebuilt_from_them_line_for_line(capsys):
    """An evaluation whose command kept its games (``--records``) is what those committed games give."""
    import shlex
    from pathlib import Path

    from benchmarks import agent as bench

    root = Path(__file__).resolve().parents[2]
    checked = []
    for name in SHIPPED:
        text = (trained.agent_folder(name) / "evaluation.txt").read_text()
        argv = shlex.split(text.splitlines()[0].removeprefix("$ python benchmarks/agent.py "))
        if "--records" not in argv:
            continue
        records = root / argv[argv.index("--records") + 1]
        assert records.is_file(), f"{name}'s evaluation names {records}, which is not committed"
        assert bench.main([name, "--from-records", str(records)]) == 0
        rebuilt = capsys.readouterr().out.splitlines()
        assert rebuilt[1].startswith("(this report rebuilt from its games' records")
        named = bool(json.loads(records.read_text().splitlines()[0]).get("machine"))
        # records that name no machine cannot give the machine line back
        expected = [x for x in text.splitlines() if named or not x.startswith("machine: ")]
        got = [x for x in [rebuilt[0], *rebuilt[2:]] if named or not x.startswith("machine: ")]
        assert got == expected, name
        checked.append(name)
    assert "BeClone-competition" in checked

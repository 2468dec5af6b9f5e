"""The real backend end to end: demos, BC, A2C chunks, gauntlets and ratings, with tiny budgets."""

import dataclasses
import json

import numpy as np
import pytest

from beclone.cli import main
from beclone.league.plan import PlanError, load_plan
from beclone.league.run import LeagueConfig, best_start, run
from beclone.league.stages import LocalBackend, bc_config, demo_config, make_league_venv
from beclone.league.state import load_state

TINY = """
[league]
name = "tiny"
maps = ["4x4/baseTwoWorkersMaxResources4x4.xml"]
max_cycles = 120
generations = 2
seed = 3
[demos]
experts = ["beclone.learn.evaluate:CeilingHarvester"]
games = 2
options = { keep_types = ["move", "harvest", "return"], units = "harvesters" }
[bc]
options = { epochs = 2, hidden = [16, 16] }
[a2c]
num_envs = 4
chunk_steps = 240
options = { masking = true, reward = "completed" }
[pool]
scripted = ["Idle", "WorkerRush"]
[snapshots]
every_steps = 480
[evaluation]
games = 2
workers = 0
[exploiter]
enabled = true
steps = 240
"""


@pytest.fixture
def plan_file(tmp_path):
    p = tmp_path / "tiny.toml"
    p.write_text(TINY)
    return p


def test_cli_run_status_report(plan_file, tmp_path, capsys):
    folder = tmp_path / "L"
    assert main(["league", "run", str(plan_file), "--dir", str(folder), "--quiet"]) == 0
    state = load_state(folder)
    assert state.stage == "done"
    names = [m["name"] for m in state.members]
    assert names == ["Idle", "WorkerRush", "bc", "main-g1", "exploiter-g1", "main-g2", "exploiter-g2"]
    assert state.learners["main"].steps == 960
    # every gauntlet went through the tournament runner into its own results store
    for name in ("bc", "main-g1", "main-g2", "exploiter-g1"):
        lines = (folder / "games" / name / "results.jsonl").read_text().splitlines()
        recs = [json.loads(x) for x in lines]
        assert recs and all(name in (r["p0"], r["p1"]) for r in recs)
        # seats swapped: the challenger plays both seats
        assert {r["p0"] == name for r in recs} == {True, False}
    last = state.ratings[-1]["ratings"]
    assert last["Idle"]["rating"] == 0.0 and set(last) >= {"bc", "main-g1", "main-g2"}
    # training games were drawn from the mix, from both seats
    chunks = [h for h in state.history if h["role"] == "main"]
    assert sum(h["games"] for h in chunks) > 0
    assert all(0 <= h["distinct_games"] <= h["games"] for h in chunks)  # the env's games carry digests
    capsys.readouterr()
    assert main(["league", "status", str(folder)]) == 0
    out = capsys.readouterr().out
    assert "main-g2" in out and "opponent mix of main" in out and "self_play" in out
    assert main(["league", "report", str(folder)]) == 0
    report = folder / "report"
    for f in ("report.md", "ratings.png", "payoff.png", "training.png", "summary.json"):
        assert (report / f).is_file() and (report / f).stat().st_size > 0, f
    md = (report / "report.md").read_text()
    assert "| main-g2 | main | 2 | 960 |" in md and "## Against the scripted bots" in md
    # every figure says how many distinct games stand behind it
    from beclone.league.evaluation import league_records
    from beclone.tournament.results import distinct

    records = league_records(folder / "games")
    n, unknown = distinct(records)
    assert unknown == 0 and 0 < n <= len(records)
    assert f"{len(records)} evaluation games" in md and f"{n} distinct." in md
    summary = json.loads((report / "summary.json").read_text())
    row = next(r for r in summary["members"] if r["name"] == "main-g2")
    assert 0 < row["distinct"] <= row["games"] and set(row["vs_scripted_distinct"]) == {"Idle", "WorkerRush"}
    assert "distinct" in out
    # the evaluation protocol: greedy and sampled, both seats, trained and unseen maps, distinct games
    capsys.readouterr()
    args = ["league", "evaluate", str(folder), "--member", "main-g2", "--games", "2", "--workers", "0"]
    assert main([*args, "--unseen-maps", "4x4/baseTwoWorkers4x4.xml", "--opening", "5"]) == 0
    out = capsys.readouterr().out
    for mode in ("greedy", "sampled"):
        recs = [json.loads(x) for x in (folder / "evaluation" / mode / "main-g2" / "results.jsonl").open()]
        assert len(recs) == 2 * 2 * 2 and {r["opening"] for r in recs} == {5}  # bots x maps x seats
        assert {r["map"] for r in recs} == {"baseTwoWorkersMaxResources4x4", "baseTwoWorkers4x4"}
    assert "| WorkerRush | greedy | unseen |" in out and "| Idle | sampled | trained |" in out
    assert "distinct" in out and "unseen baseTwoWorkers4x4" in out
    assert main(["league", "report", str(folder)]) == 0
    md = (report / "report.md").read_text()
    assert "## Evaluation protocol" in md and "| Idle | greedy | trained |" in md
    summary = json.loads((report / "summary.json").read_text())
    assert {(r["bot"], r["mode"], r["maps"]) for r in summary["protocol"]["main-g2"]} == {
        (b, m, k) for b in ("Idle", "WorkerRush") for m in ("greedy", "sampled") for k in ("trained", "unseen")
    }
    assert main([*args, "--unseen-maps", "8x8/basesWorkers8x8.xml"]) == 2  # another board size
    assert "8x8" in capsys.readouterr().err
    assert main([*args[:3], "--member", "nobody"]) == 2


def test_resume_after_a_kill_in_training(plan_file, tmp_path, monkeypatch):
    folder = tmp_path / "L"
    real = LocalBackend.train
    calls = {"n": 0}

    def dying(self, plan, request):
        calls["n"] += 1
        if calls["n"] == 2:
            raise KeyboardInterrupt
        return real(self, plan, request)

    monkeypatch.setattr(LocalBackend, "train", dying)
    with pytest.raises(KeyboardInterrupt):
        run(LeagueConfig(str(plan_file), str(folder), verbose=False))
    state = load_state(folder)
    assert state.stage == "train" and state.learners["main"].chunk == 1
    monkeypatch.setattr(LocalBackend, "train", real)
    # demos and BC are not redone; training goes on from the first chunk's checkpoint
    monkeypatch.setattr(LocalBackend, "collect_demos", lambda *a: pytest.fail("demos recorded again"))
    monkeypatch.setattr(LocalBackend, "train_bc", lambda *a: pytest.fail("BC trained again"))
    state = run(LeagueConfig(str(plan_file), str(folder), verbose=False))
    assert state.stage == "done" and state.learners["main"].steps == 960


def test_seat_swapped_venv_numbers_rows_and_envs_across_halves(plan_file):
    plan = load_plan(plan_file)
    venv = make_league_venv(plan, seed=1)
    assert venv.num_envs == 4 and venv.num_rows == 4
    assert list(venv.seats) == [0, 0, 1, 1] and list(venv.env_index) == [0, 1, 2, 3]
    venv.set_opponent(3, "WorkerRush")
    obs, masks = venv.reset(seed=5)
    assert obs.shape == (4, *venv.observation_shape) and masks.shape[0] == 4
    rng = np.random.default_rng(0)
    ended = []
    for _ in range(130):
        actions = np.stack([rng.integers(0, n, size=4) for n in venv.action_nvec], axis=1)
        obs, masks, rewards, dones, infos = venv.step(actions)
        assert infos["learning"].all()
        ended += infos["episodes"]
    assert sorted(e["env"] for e in ended[:4]) == [0, 1, 2, 3]
    states = venv.game_states()
    assert len(states) == 4 and all(gs.time > 0 for gs in states)
    assert {e["seat"] for e in ended if e["env"] >= 2} == {1}


def test_phase_options_are_checked(plan_file, tmp_path):
    plan = load_plan(plan_file)
    assert demo_config(plan, tmp_path / "d").units == "harvesters"
    assert bc_config(plan, [tmp_path / "d"], tmp_path / "b").hidden == (16, 16)
    bad = tmp_path / "bad.toml"
    bad.write_text(TINY.replace("epochs = 2,", "epochs = 2, epoch = 3,"))
    with pytest.raises(PlanError, match=r"bc\.options\.epoch is not a setting of BCConfig"):
        bc_config(load_plan(bad), [tmp_path / "d"], tmp_path / "b")
    bad.write_text(TINY.replace("masking = true,", "masking = true, seed = 4,"))
    with pytest.raises(PlanError, match=r"a2c\.options\.seed is set by the league"):
        run(LeagueConfig(str(bad), str(tmp_path / "B"), verbose=False))


def test_unknown_bots_and_maps_stop_before_any_work(plan_file, tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(TINY.replace('scripted = ["Idle", "WorkerRush"]', 'scripted = ["Idle", "NoSuchBot"]'))
    with pytest.raises(PlanError, match=r"pool\.scripted\[1\]: unknown policy 'NoSuchBot'"):
        run(LeagueConfig(str(bad), str(tmp_path / "B"), verbose=False))
    bad.write_text(TINY.replace('maps = ["4x4/baseTwoWorkersMaxResources4x4.xml"]', 'maps = ["4x4/nope.xml"]'))
    with pytest.raises(PlanError, match=r"league\.maps\[0\]"):
        run(LeagueConfig(str(bad), str(tmp_path / "C"), verbose=False))
    assert not (tmp_path / "B" / "demos").exists() and not (tmp_path / "C" / "demos").exists()


def _free_port():
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_an_unreachable_socket_member_stops_the_league_before_any_work(tmp_path, capsys):
    port = _free_port()
    bad = tmp_path / "sock.toml"
    bad.write_text(TINY.replace('scripted = ["Idle", "WorkerRush"]', f'scripted = ["Idle", "socket:127.0.0.1:{port}"]'))
    code = main(["league", "run", str(bad), "--dir", str(tmp_path / "L"), "--quiet"])
    err = capsys.readouterr().err.strip()
    assert code == 2, err
    assert "\n" not in err and "pool.scripted[1]" in err and f"cannot connect to 127.0.0.1:{port}" in err
    assert not (tmp_path / "L" / "demos").exists() and not (tmp_path / "L" / "league.json").exists()


def test_a_socket_member_is_connected_once_by_the_plan_check(plan_file, tmp_path):
    import socket
    import threading

    server = socket.create_server(("127.0.0.1", 0))
    port = server.getsockname()[1]
    seen = []

    def serve():
        conn, _ = server.accept()
        with conn:
            conn.sendall(b"BeClone test server\n")
            seen.append(conn.recv(1))  # b"": the check closed the connection

    t = threading.Thread(target=serve, daemon=True)
    t.start()
    ok = tmp_path / "sock.toml"
    ok.write_text(TINY.replace('scripted = ["Idle", "WorkerRush"]', f'scripted = ["Idle", "socket:127.0.0.1:{port}"]'))
    LocalBackend(verbose=False).check_plan(load_plan(ok))
    t.join(10)
    server.close()
    assert seen == [b""]


def test_a_gridnet_learner_trains_a_chunk_against_per_env_opponents(plan_file, tmp_path):
    import dataclasses

    from beclone.league.run import TrainRequest
    from beclone.learn.checkpoint import save_checkpoint
    from beclone.learn.model import build_network

    plan = load_plan(plan_file)
    plan = dataclasses.replace(plan, a2c=dataclasses.replace(plan.a2c, representation="gridnet", num_envs=2))
    venv = make_league_venv(plan, seed=0)
    rep = venv.representation
    save_checkpoint(
        tmp_path / "init.pt", build_network(rep.observation_shape, rep.action_nvec, "mlp", (16,)), rep.describe()
    )
    backend = LocalBackend(verbose=False)
    request = TrainRequest(
        "main",
        tmp_path / "init.pt",
        tmp_path / "out.pt",
        ["WorkerRush", "Idle"],
        {"WorkerRush": "WorkerRush", "Idle": "Idle"},
        64,
        1,
    )
    result = backend.train(plan, request)
    assert (tmp_path / "out.pt").is_file() and result.steps >= 64
    # the next chunk goes on with the same trainer and the same games
    live = backend._live["main"].trainer
    request2 = dataclasses.replace(
        request, init=tmp_path / "out.pt", out=tmp_path / "out2.pt", opponents=["Idle", "Idle"]
    )
    backend.train(plan, request2)
    assert backend._live["main"].trainer is live and live.global_step >= 128


GRIDNET = """
[league]
name = "grid"
maps = ["4x4/baseTwoWorkersMaxResources4x4.xml"]
max_cycles = 100
generations = 1
seed = 5
[demos]
experts = ["WorkerSwarm"]
opponents = ["Idle", "WorkerRush"]
games = 2
options = { skip_prob = 0.05 }
[bc]
options = { epochs = 2, encoder = "fcn", hidden = [8] }
dagger_rounds = 1
dagger_games = 1
[a2c]
representation = "gridnet"
repr_options = { rotate = true }
num_envs = 2
chunk_steps = 64
options = { masking = true }
[pool]
scripted = ["Idle"]
[snapshots]
every_steps = 64
[evaluation]
games = 2
workers = 0
greedy = true
[exploiter]
enabled = false
"""


def test_a_gridnet_learner_goes_through_demos_bc_and_a2c(tmp_path):
    plan_file = tmp_path / "grid.toml"
    plan_file.write_text(GRIDNET)
    folder = tmp_path / "G"
    assert main(["league", "run", str(plan_file), "--dir", str(folder), "--quiet"]) == 0
    state = load_state(folder)
    assert state.stage == "done"
    assert [m["name"] for m in state.members] == ["Idle", "bc", "bc-d1", "main-g1"]
    manifest = json.loads(next(folder.rglob("manifest.json")).read_text())
    assert manifest["representation"]["name"] == "gridnet" and manifest["samples"] > 0
    assert manifest["samples_by_action_type"]["move"] > 0
    assert manifest["opponents"] == ["Idle", "WorkerRush"] and manifest["representation"]["options"]["rotate"] is True
    assert manifest["skipped"].get("withheld", 0) > 0
    # one DAgger round: the BC network drove, the expert labelled, and BC went on from there
    dagger = json.loads((folder / "bc-dagger-1" / "demos" / "manifest.json").read_text())
    assert dagger["driver"] == f"checkpoint:{(folder / 'bc' / 'final.pt').resolve()}"
    assert dagger["games_per_expert"] == 1 and dagger["samples"] > 0
    members = {m["name"]: m for m in state.members}
    assert members["bc-d1"]["checkpoint"] == "bc-dagger-1/bc/final.pt"
    # both BC members played their gauntlets; the learner starts from the better one
    assert set(state.scores) >= {"bc", "bc-d1"} and set(state.scores["bc-d1"]) == {"Idle", "bc"}
    ratings = {n: v["rating"] for n, v in state.ratings[1]["ratings"].items()}  # after bc-d1's gauntlet
    assert [r["after"] for r in state.ratings[:2]] == ["bc", "bc-d1"]
    assert state.start == best_start(["bc", "bc-d1"], state.scores, ["Idle"], ratings)
    assert state.bc_checkpoint == members[state.start]["checkpoint"]
    assert members["main-g1"]["parent"] == state.start
    assert main(["league", "status", str(folder)]) == 0
    assert main(["league", "report", str(folder)]) == 0
    md = (folder / "report" / "report.md").read_text()
    assert f"the learners started from {state.start}, of the BC members bc, bc-d1" in md
    assert "| bc-d1 | bc |" in md
    summary = json.loads((folder / "bc-dagger-1" / "bc" / "summary.json").read_text())
    assert summary["samples"] == manifest["samples"] + dagger["samples"]
    assert state.learners["main"].steps >= 64


def test_greedy_evaluation_applies_to_learned_members_only(plan_file, tmp_path):
    from beclone.league.evaluation import gauntlet_participants

    plan = load_plan(plan_file)
    opponents = [("Idle", "Idle"), ("main-g1", "checkpoint:/x/main-g1.pt")]
    sampled = gauntlet_participants(plan, ("bc", "checkpoint:/x/bc.pt"), opponents)
    assert all(p.kwargs == {} for p in sampled)
    greedy_file = tmp_path / "greedy.toml"
    greedy_file.write_text(TINY.replace("workers = 0\n", "workers = 0\ngreedy = true\n"))
    greedy = gauntlet_participants(load_plan(greedy_file), ("bc", "checkpoint:/x/bc.pt"), opponents)
    assert [p.kwargs for p in greedy] == [{"greedy": True}, {}, {"greedy": True}]


TWO_SIZES = """
[league]
name = "two"
maps = ["4x4/basesWorkers4x4.xml", "NoWhereToRun9x8.xml"]
max_cycles = 60
generations = 1
seed = 7
[demos]
experts = ["WorkerSwarm"]
opponents = ["Idle"]
games = 1
options = { seats = [0, 1] }
[bc]
options = { epochs = 1, encoder = "fcn", hidden = [8] }
dagger_rounds = 1
dagger_games = 1
[a2c]
representation = "gridnet"
repr_options = { rotate = true }
num_envs = 4
chunk_steps = 240
options = { masking = true, n_steps = 8 }
[pool]
scripted = ["Idle", "WorkerRush", "NaiveMCTS(iterations=2, time_budget=0)"]
[snapshots]
every_steps = 240
[evaluation]
games = 2
workers = 0
greedy = true
[exploiter]
enabled = false
"""


def test_a_league_on_maps_of_two_board_sizes(tmp_path, capsys):
    plan_file = tmp_path / "two.toml"
    plan_file.write_text(TWO_SIZES)
    folder = tmp_path / "T"
    assert main(["league", "run", str(plan_file), "--dir", str(folder), "--quiet"]) == 0
    state = load_state(folder)
    assert state.stage == "done"
    mcts = "NaiveMCTS(iterations=2, time_budget=0)"
    assert [m["name"] for m in state.members] == ["Idle", "WorkerRush", mcts, "bc", "bc-d1", "main-g1"]
    # demonstrations (and the DAgger round's) kept apart by board size
    for demos in (folder / "demos", folder / "bc-dagger-1" / "demos"):
        manifest = json.loads((demos / "manifest.json").read_text())
        assert [b["board"] for b in manifest["boards"]] == ["4x4", "9x8"]
        assert all(b["samples"] > 0 for b in manifest["boards"])
        assert json.loads((demos / "9x8" / "manifest.json").read_text())["representation"]["width"] == 9
    # BC, and DAgger on all the data so far, trained on both sizes
    bc = json.loads((folder / "bc" / "summary.json").read_text())
    dagger = json.loads((folder / "bc-dagger-1" / "bc" / "summary.json").read_text())
    assert set(bc["boards"]) == set(dagger["boards"]) == {"4x4", "9x8"}
    assert dagger["boards"]["9x8"]["samples"] > bc["boards"]["9x8"]["samples"]
    # the learner's chunk played games on both sizes
    chunk = next(h for h in state.history if h["role"] == "main")
    assert (
        chunk["games_4x4"] > 0 and chunk["games_9x8"] > 0 and chunk["games_4x4"] + chunk["games_9x8"] == chunk["games"]
    )
    # every gauntlet played every map
    for name in ("bc", "bc-d1", "main-g1"):
        recs = [json.loads(x) for x in (folder / "games" / name / "results.jsonl").read_text().splitlines()]
        assert {r["map"] for r in recs} == {"basesWorkers4x4", "NoWhereToRun9x8"}
    # a matching dataset is recognised (a resumed league reuses it)
    assert LocalBackend().dataset_matches(load_plan(plan_file), folder / "demos")
    capsys.readouterr()
    assert main(["league", "status", str(folder)]) == 0
    out = capsys.readouterr().out
    assert "by map (score, W-D-L)" in out and "NoWhereToRun9x8" in out and "basesWorkers4x4" in out
    curve = out[out.index("worst case against the scripted bots") :].splitlines()
    assert [line.split()[0] for line in curve[2:5]] == ["bc", "bc-d1", "main-g1"]
    assert main(["league", "report", str(folder)]) == 0
    md = (folder / "report" / "report.md").read_text()
    assert "## By map" in md and "| vs | NoWhereToRun9x8 | basesWorkers4x4 |" in md
    assert "## Worst case" in md and "| bc | " in md[md.index("## Worst case") :]
    summary = json.loads((folder / "report" / "summary.json").read_text())
    main_row = next(r for r in summary["members"] if r["name"] == "main-g1")
    assert set(main_row["by_map"]) == {"basesWorkers4x4", "NoWhereToRun9x8"}
    assert sum(sum(c.values()) for c in main_row["by_map"]["NoWhereToRun9x8"].values()) == 10
    # the search bot played on its iteration budget
    config = json.loads((folder / "games" / "main-g1" / "config.json").read_text())
    entry = next(p for p in config["config"]["participants"] if p["name"] == mcts)
    assert entry["spec"] == "NaiveMCTS" and entry["kwargs"] == {"iterations": 2, "time_budget": 0}


@pytest.mark.parametrize(
    "change, message",
    [
        (
            ('encoder = "fcn"', 'encoder = "conv"'),
            r"two.toml: league.maps mixes board sizes \(4x4, 9x8\), but bc.options.encoder is 'conv'.*"
            r'set bc.options.encoder = "fcn"',
        ),
        (
            ('options = { epochs = 1, encoder = "fcn", hidden = [8] }', "options = { epochs = 1 }"),
            r"bc.options.encoder is 'mlp'",
        ),
        (
            ('representation = "gridnet"\nrepr_options = { rotate = true }', 'representation = "global"'),
            r"league.maps mixes board sizes \(4x4, 9x8\), but a2c.representation is 'global'",
        ),
        (("num_envs = 4", "num_envs = 1"), r"a2c.num_envs is 1, fewer than the 2 board sizes of league.maps"),
    ],
)
def test_several_board_sizes_need_an_fcn_gridnet_plan(tmp_path, capsys, change, message):
    plan_file = tmp_path / "two.toml"
    plan_file.write_text(TWO_SIZES.replace(*change))
    with pytest.raises(PlanError, match=message):
        LocalBackend().check_plan(load_plan(plan_file))
    folder = tmp_path / "T"
    assert main(["league", "run", str(plan_file), "--dir", str(folder), "--quiet"]) == 2
    assert not (folder / "demos").exists()
    assert "league.maps mixes board sizes" in capsys.readouterr().err or "num_envs" in message


def test_a_scripted_member_with_bad_arguments_stops_the_plan_check(tmp_path):
    plan_file = tmp_path / "two.toml"
    plan_file.write_text(TWO_SIZES.replace("NaiveMCTS(iterations=2, time_budget=0)", "NaiveMCTS(2)"))
    with pytest.raises(PlanError, match=r"two.toml: pool.scripted\[2\]: .*keywords with literal values"):
        LocalBackend().check_plan(load_plan(plan_file))
    plan_file.write_text(TWO_SIZES.replace("NaiveMCTS(iterations=2, time_budget=0)", "NaiveMCTS(iterationz=2)"))
    with pytest.raises(PlanError, match=r"pool.scripted\[2\]: .*iterationz"):
        LocalBackend().check_plan(load_plan(plan_file))


def test_the_shipped_competition_plan_passes_the_plan_check():
    from beclone.league.stages import league_boards

    plan = load_plan("tournaments/league-competition.toml")
    LocalBackend(verbose=False).check_plan(plan)  # maps load, every bot builds, the sizes suit the network
    assert league_boards(plan) == {
        "8x8": ["8x8/basesWorkers8x8A.xml", "8x8/FourBasesWorkers8x8.xml"],
        "9x8": ["NoWhereToRun9x8.xml"],
    }
    assert plan.bc.options["encoder"] == "fcn" and plan.a2c.representation == "gridnet"
    assert set(plan.demos.experts) == {"Mayari", "CoacAI"}
    assert set(plan.pool.scripted) == {
        "WorkerRush",
        "LightRush",
        "HeavyRush",
        "RangedRush",
        "WorkerDefense",
        "LightDefense",
        "RandomBiased",
        "Idle",
        "CoacAI",
        "Mayari",
        "NaiveMCTS(iterations=20, time_budget=0)",
    }
    assert plan.league.time_limit_s > 0
    # the competition's cycle limits: 3000 on the 8x8 maps, 4000 on NoWhereToRun9x8, in training and evaluation
    assert plan.maps_max_cycles() == (3000, 3000, 4000)
    assert [plan.eval_map_max_cycles(m) for m in plan.league.maps] == [3000, 3000, 4000]


def test_the_competition_expert_plan_is_the_competition_plan_taught_by_competition_expert():
    base = load_plan("tournaments/league-competition.toml")
    plan = load_plan("tournaments/league-competition-expert.toml")
    LocalBackend(verbose=False).check_plan(plan)
    assert list(plan.demos.experts) == ["CompetitionExpert"]
    assert plan.league.name == "competition-expert" and plan.demos.games == 2
    assert plan.league.maps == base.league.maps and plan.maps_max_cycles() == base.maps_max_cycles()
    assert (plan.bc, plan.a2c, plan.pool, plan.mix, plan.evaluation) == (
        base.bc,
        base.a2c,
        base.pool,
        base.mix,
        base.evaluation,
    )


def _same_sections(plan, base, *names: str) -> None:
    """Plan tables ``names`` equal between two plans (each named on failure)."""
    for name in names:
        assert getattr(plan, name) == getattr(base, name), name


def test_the_competition_dagger_plan_is_the_expert_plan_with_dagger_rounds():
    base = load_plan("tournaments/league-competition-expert.toml")
    plan = load_plan("tournaments/league-competition-dagger.toml")
    LocalBackend(verbose=False).check_plan(plan)
    assert plan.league.name == "competition-dagger" and plan.league.time_limit_s <= 7200
    assert dataclasses.replace(plan.league, name=base.league.name, time_limit_s=base.league.time_limit_s) == base.league
    _same_sections(plan, base, "demos", "a2c", "pool", "mix", "snapshots", "evaluation", "exploiter")
    assert plan.bc.options == base.bc.options and base.bc.dagger_rounds == 0
    assert plan.bc.dagger_rounds >= 1 and 0 < plan.bc.dagger_greedy_games < plan.bc.dagger_games
    # DAgger's games are capped below NoWhereToRun9x8's 4000 cycles; greedy ones need the gauntlets' opening
    assert plan.dagger_maps_max_cycles() == (1500, 1500, 1500) and plan.evaluation.opening > 0


def test_the_competition_balanced_plan_is_the_dagger_plan_with_a_type_balanced_clone():
    base = load_plan("tournaments/league-competition-dagger.toml")
    plan = load_plan("tournaments/league-competition-balanced.toml")
    LocalBackend(verbose=False).check_plan(plan)
    assert plan.league.name == "competition-balanced" and plan.league.time_limit_s <= 7200
    assert dataclasses.replace(plan.league, name=base.league.name) == base.league
    _same_sections(plan, base, "demos", "a2c", "pool", "mix", "snapshots", "evaluation", "exploiter")
    assert plan.bc.options == base.bc.options | {"epochs": 15, "patience": 3, "type_balance": 0.5}
    assert dataclasses.replace(plan.bc, options=base.bc.options, dagger_rounds=base.bc.dagger_rounds) == base.bc
    assert plan.bc.dagger_rounds == 3


def test_the_competition_money_plan_is_the_balanced_plan_with_the_money_planes():
    base = load_plan("tournaments/league-competition-balanced.toml")
    plan = load_plan("tournaments/league-competition-money.toml")
    LocalBackend(verbose=False).check_plan(plan)
    assert plan.league.name == "competition-money"
    assert dataclasses.replace(plan.league, name=base.league.name) == base.league
    assert plan.a2c.repr_options == base.a2c.repr_options | {"money": True}
    assert dataclasses.replace(plan.a2c, repr_options=base.a2c.repr_options) == base.a2c
    _same_sections(plan, base, "demos", "bc", "pool", "mix", "snapshots", "evaluation", "exploiter")


LIMITS = """
[league]
name = "limits"
maps = ["4x4/baseTwoWorkersMaxResources4x4.xml", { path = "4x4/basesWorkers4x4.xml", max_cycles = 90 }]
max_cycles = 40
generations = 1
seed = 2
[demos]
experts = ["beclone.learn.evaluate:CeilingHarvester"]
games = 1
options = { keep_types = ["move", "harvest", "return"], units = "harvesters" }
[bc]
options = { epochs = 1, hidden = [16] }
dagger_rounds = 1
dagger_games = 1
[a2c]
num_envs = 4
chunk_steps = 400
options = { masking = true, reward = "completed" }
[pool]
scripted = ["Idle"]
[snapshots]
every_steps = 400
[evaluation]
games = 2
workers = 0
unseen_maps = [{ path = "4x4/baseTwoWorkers4x4.xml", max_cycles = 25 }]
[exploiter]
enabled = false
"""


def test_each_map_plays_to_its_own_cycle_limit(tmp_path, monkeypatch):
    from beclone.env.vector import VecEnv
    from beclone.league.evaluation import play_protocol
    from beclone.learn.datasets import load_dataset

    episodes = []
    real_step = VecEnv.step

    def step(self, actions):
        out = real_step(self, actions)
        episodes.extend(out[4]["episodes"])
        return out

    monkeypatch.setattr(VecEnv, "step", step)
    plan_file = tmp_path / "limits.toml"
    plan_file.write_text(LIMITS)
    plan = load_plan(plan_file)
    assert plan.maps_max_cycles() == (40, 90)
    folder = tmp_path / "L"
    run(LeagueConfig(plan=str(plan_file), dir=str(folder), verbose=False))
    assert load_state(folder).stage == "done"
    limit = {"baseTwoWorkersMaxResources4x4": 40, "basesWorkers4x4": 90}
    # demonstrations: the harvester's game on the first map is cut at 40 cycles, the second map's runs past it
    manifest = json.loads((folder / "demos" / "manifest.json").read_text())
    assert manifest["max_cycles"] == 40 and manifest["map_cycles"] == [40, 90]
    data = load_dataset(folder / "demos")
    times = {g: int(data.time[data.game == g].max()) for g in (0, 1)}  # game 0 on the first map, 1 on the second
    assert times[0] < 40 < times[1] < 90
    # DAgger's games too (the clone plays, the harvester labels)
    dagger = folder / "bc-dagger-1" / "demos"
    assert json.loads((dagger / "manifest.json").read_text())["map_cycles"] == [40, 90]
    data = load_dataset(dagger)
    times = {g: int(data.time[data.game == g].max()) for g in (0, 1)}
    assert times[0] < 40 < times[1] < 90
    # A2C: every env's games end at their map's limit (Idle never loses in 90 cycles of a random learner)
    for ep in episodes:
        ep["map"] = ep["map"].removeprefix("4x4/").removesuffix(".xml")
    assert {ep["map"] for ep in episodes} == set(limit)
    for ep in episodes:
        assert ep["length"] <= limit[ep["map"]]
    for name, cycles in limit.items():
        assert max(ep["length"] for ep in episodes if ep["map"] == name) == cycles
    # gauntlets: each map's games scheduled with, and ended by, its own limit
    recs = [
        json.loads(x)
        for m in ("bc", "bc-d1")
        for x in (folder / "games" / m / "results.jsonl").read_text().splitlines()
    ]
    assert {r["map"] for r in recs} == set(limit)
    for r in recs:
        assert r["max_cycles"] == limit[r["map"]] and r["cycles"] <= limit[r["map"]]
        assert r["cycles"] == limit[r["map"]]  # a harvester's clone against Idle: nobody wins
    snap = [json.loads(x) for x in (folder / "games" / "main-g1" / "results.jsonl").read_text().splitlines()]
    assert {r["map"] for r in snap} == set(limit)
    assert all(r["max_cycles"] == limit[r["map"]] and r["cycles"] <= limit[r["map"]] for r in snap)
    # the evaluation protocol: the unseen map plays to its own limit too
    bc = next(m for m in load_state(folder).members if m["name"] == "bc")
    out = play_protocol(
        folder,
        plan,
        "bc",
        f"checkpoint:{folder / bc['checkpoint']}",
        [("Idle", "Idle")],
        games=2,
        workers=0,
        seed=1,
        modes=("sampled",),
    )
    got = {(r["map"], r["max_cycles"]) for r in out["sampled"]}
    assert got == {
        ("baseTwoWorkersMaxResources4x4", 40),
        ("basesWorkers4x4", 90),
        ("baseTwoWorkers4x4", 25),
    }
    # the report names each map's limit
    assert main(["league", "report", str(folder)]) == 0
    md = (folder / "report" / "report.md").read_text()
    assert "4x4/baseTwoWorkersMaxResources4x4.xml (40 cycles), 4x4/basesWorkers4x4.xml (90 cycles)" in md
    # an exported agent says each map's limit
    from beclone.league.export import export_agent

    agent = json.loads((export_agent(folder, "Limits-4x4", "0123abc", out=tmp_path / "x") / "agent.json").read_text())
    assert agent["map_max_cycles"] == {
        "4x4/baseTwoWorkersMaxResources4x4.xml": 40,
        "4x4/basesWorkers4x4.xml": 90,
    }


def test_a_changed_map_limit_is_another_plan_and_another_dataset(tmp_path):
    plan_file = tmp_path / "limits.toml"
    plan_file.write_text(LIMITS)
    folder = tmp_path / "L"
    a = load_plan(plan_file)
    LocalBackend(verbose=False).collect_demos(a, folder / "demos")
    assert LocalBackend().dataset_matches(a, folder / "demos")
    plan_file.write_text(LIMITS.replace("max_cycles = 90", "max_cycles = 80"))
    b = load_plan(plan_file)
    assert a.identity() != b.identity()
    assert not LocalBackend().dataset_matches(b, folder / "demos")  # recorded to other limits: not reused
    plain = tmp_path / "plain.toml"
    plain.write_text(
        LIMITS.replace(
            '{ path = "4x4/basesWorkers4x4.xml", max_cycles = 90 }',
            '"4x4/basesWorkers4x4.xml"',
        )
    )
    assert load_plan(plain).identity() not in (a.identity(), b.identity())
    assert not LocalBackend().dataset_matches(load_plan(plain), folder / "demos")


def test_dagger_games_have_a_cap_and_rounds_their_own_epochs(tmp_path):
    from beclone.learn.datasets import load_dataset

    plan_file = tmp_path / "capped.toml"
    plan_file.write_text(
        LIMITS.replace("dagger_games = 1", "dagger_games = 1\ndagger_max_cycles = 60\ndagger_epochs = 2")
    )
    plan = load_plan(plan_file)
    assert plan.maps_max_cycles() == (40, 90) and plan.dagger_maps_max_cycles() == (40, 60)
    folder = tmp_path / "L"
    run(LeagueConfig(plan=str(plan_file), dir=str(folder), verbose=False))
    assert load_state(folder).stage == "done"
    # the demonstrations play to the maps' limits, DAgger's games to the cap below them
    assert json.loads((folder / "demos" / "manifest.json").read_text())["map_cycles"] == [40, 90]
    dagger = folder / "bc-dagger-1" / "demos"
    assert json.loads((dagger / "manifest.json").read_text())["map_cycles"] == [40, 60]
    data = load_dataset(dagger)
    times = {g: int(data.time[data.game == g].max()) for g in (0, 1)}
    assert times[0] < 40 < times[1] < 60

    # BC trains options.epochs (1), the DAgger round dagger_epochs (2)
    def epochs(d):
        rows = (folder / d / "metrics.csv").read_text().splitlines()[1:]
        return [r.split(",")[1] for r in rows if r.startswith("bc,")]

    assert epochs("bc") == ["1"] and epochs("bc-dagger-1/bc") == ["1", "2"]
    # the gauntlets still play to the maps' own limits
    recs = [json.loads(x) for x in (folder / "games" / "bc-d1" / "results.jsonl").read_text().splitlines()]
    assert {r["max_cycles"] for r in recs} == {40, 90}


def test_dagger_games_run_on_bcs_torch_threads(tmp_path, monkeypatch):
    import torch

    import beclone.learn.demos as demos

    class Stop(Exception):
        pass

    seen = []

    def record(cfg, progress=False):
        seen.append((torch.get_num_threads(), cfg.driver))
        raise Stop

    monkeypatch.setattr(demos, "record", record)
    plan_file = tmp_path / "grid.toml"
    plan_file.write_text(GRIDNET)
    before = torch.get_num_threads()
    try:
        torch.set_num_threads(2)  # as a fresh process on two cores: a league resumed at a DAgger round
        with pytest.raises(Stop):
            LocalBackend(verbose=False).train_dagger(
                load_plan(plan_file), [tmp_path / "d"], 1, tmp_path / "bc.pt", tmp_path / "bc"
            )
    finally:
        torch.set_num_threads(before)
    assert seen == [(1, f"checkpoint:{(tmp_path / 'bc.pt').resolve()}")]


def test_opponents_with_their_own_games_record_them_and_dagger_rounds_play_dagger_games(tmp_path):
    # the demonstrations give Idle 3 games per map (the others 1); a DAgger round plays dagger_games (1) against each
    text = LIMITS.replace('scripted = ["Idle"]', 'scripted = ["Idle", "WorkerRush"]')
    text = text.replace(
        "games = 1\noptions = { keep",
        'opponents = ["Idle", "WorkerRush"]\ngames = 1\nopponent_games = { Idle = 3 }\noptions = { keep',
    )
    plan_file = tmp_path / "own.toml"
    plan_file.write_text(text)
    plan = load_plan(plan_file)
    assert plan.demos.opponent_games == {"Idle": 3}
    folder = tmp_path / "L"
    run(LeagueConfig(plan=str(plan_file), dir=str(folder), verbose=False))
    assert load_state(folder).stage == "done"
    demos = json.loads((folder / "demos" / "manifest.json").read_text())
    games = {k: v["games"] for k, v in demos["expert_scores"].items()}
    assert demos["opponent_games"] == {"Idle": 3}
    assert sorted(games.values()) == [1, 1, 3, 3] and all((n == 3) == ("vs Idle" in k) for k, n in games.items())
    dagger = json.loads((folder / "bc-dagger-1" / "demos" / "manifest.json").read_text())
    assert "opponent_games" not in dagger and {v["games"] for v in dagger["expert_scores"].values()} == {1}
    assert LocalBackend().dataset_matches(plan, folder / "demos")
    # the same plan without the opponent's own count is another dataset
    plain = tmp_path / "plain.toml"
    plain.write_text(text.replace("opponent_games = { Idle = 3 }\n", ""))
    assert not LocalBackend().dataset_matches(load_plan(plain), folder / "demos")


def test_the_competition_clone_plan_is_the_money_plan_with_the_clone_fit_recipe_and_no_a2c():
    base = load_plan("tournaments/league-competition-money.toml")
    plan = load_plan("tournaments/league-competition-clone.toml")
    LocalBackend(verbose=False).check_plan(plan)
    assert plan.league.name == "competition-clone" and plan.league.generations == 0
    assert plan.league.maps == base.league.maps and plan.maps_max_cycles() == base.maps_max_cycles()
    assert (plan.demos.experts, plan.demos.opponents, plan.demos.games) == (
        base.demos.experts,
        base.demos.opponents,
        base.demos.games,
    )
    assert plan.demos.opponent_games == {"CoacAI": 8, "Mayari": 8} and plan.demos.options == base.demos.options
    assert plan.bc.options == base.bc.options | {"hidden": [64], "threads": 2} and plan.bc.dagger_rounds == 0
    assert plan.a2c.representation == "gridnet" and plan.a2c.repr_options == base.a2c.repr_options
    assert plan.pool.scripted == base.pool.scripted
    # judged as the goal's test: greedy, from the exact starts, 6 games per bot and map
    ev = plan.evaluation
    assert (ev.games, ev.greedy, ev.opening, ev.unseen_maps) == (6, True, 0, base.evaluation.unseen_maps)


def test_the_competition_a2c_plan_is_the_clone_plan_with_an_a2c_stage_that_keeps_the_clone():
    from beclone.league.payoff import Payoff
    from beclone.league.pool import Member, Pool
    from beclone.league.sampling import main_mix

    clone = load_plan("tournaments/league-competition-clone.toml")
    plan = load_plan("tournaments/league-competition-a2c.toml")
    LocalBackend(verbose=False).check_plan(plan)
    # the same demonstrations and BC member, so the learners start from the clone plan's champion
    assert (plan.league.maps, plan.league.seed, plan.maps_max_cycles()) == (
        clone.league.maps,
        clone.league.seed,
        clone.maps_max_cycles(),
    )
    assert plan.demos == clone.demos and plan.bc == clone.bc and plan.a2c.repr_options == clone.a2c.repr_options
    assert plan.league.generations > 0 and 0 < plan.league.time_limit_s <= 7200
    # fine-tuning that cannot unlearn the clone while the critic is new, held near it by the KL term
    opts = plan.a2c.options
    assert opts["value_trunk"] is False and opts["value_warmup"] >= plan.a2c.chunk_steps and opts["kl_coef"] > 0
    assert plan.a2c.reward_weights == {"win_loss": 1.0, "resource_gather": 0.0}
    # judged on the scripted bots alone, as the clone plan's member was: snapshots do not grow the gauntlet
    assert list(plan.evaluation.opponents) == list(plan.pool.scripted)
    ev, base = plan.evaluation, clone.evaluation
    assert (ev.games, ev.greedy, ev.opening, ev.unseen_maps) == (
        base.games,
        base.greedy,
        base.opening,
        base.unseen_maps,
    )
    # training games only against the scripted bots, NaiveMCTS never, the winners most
    pool = Pool([Member(name=n, kind="scripted", spec=n) for n in plan.pool.scripted])
    mix = main_mix(plan.mix, "main", pool, Payoff(), latest="main")
    probs = mix.probabilities
    assert probs["NaiveMCTS(iterations=20, time_budget=0)"] == 0 and "main" not in probs
    assert probs["CoacAI"] == probs["Mayari"] == max(probs.values())


def test_the_focused_a2c_plan_trains_on_two_of_the_goal_maps_and_judges_all_three():
    base = load_plan("tournaments/league-competition-a2c.toml")
    plan = load_plan("tournaments/league-competition-a2c-focus.toml")
    LocalBackend(verbose=False).check_plan(plan)
    assert plan.demos == base.demos and plan.bc == base.bc and plan.league.maps == base.league.maps
    assert plan.a2c_maps() == ("8x8/basesWorkers8x8A.xml", "NoWhereToRun9x8.xml")
    assert 0 < plan.league.time_limit_s <= 7200
    venv = make_league_venv(plan, seed=0)
    try:
        assert venv.num_envs == 8 and venv.labels == ["8x8", "9x8"]
        names = [[m.name for half in board.halves for m in half.maps] for board in venv.boards]
        assert [board.num_envs for board in venv.boards] == [4, 4]
    finally:
        venv.close()
    assert names == [["8x8/basesWorkers8x8A.xml"] * 2, ["NoWhereToRun9x8.xml"] * 2]


SEEDS = TINY.replace("generations = 2", "generations = 0").replace(
    'options = { keep_types = ["move", "harvest", "return"], units = "harvesters" }',
    'options = { keep_types = ["move", "harvest", "return"], units = "harvesters" }\n'
    "extra = [{ seed = 50, games = 1, options = { skip_prob = 0.2 } }]",
)


def _weights(path):
    import torch

    return torch.load(path, map_location="cpu", weights_only=False)["state_dict"]


@pytest.mark.parametrize("workers", [1, 2])
def test_extra_demos_and_bc_seeds_train_every_member_on_every_dataset(tmp_path, workers):
    import torch

    p = tmp_path / "seeds.toml"
    p.write_text(SEEDS.replace("[bc]\n", f"[bc]\nseeds = [4, 7]\nworkers = {workers}\n"))
    plan = load_plan(p)
    # the extra set: its own seed, games and withheld commands, the rest of [demos]
    cfg = demo_config(plan, tmp_path / "x", 1)
    assert (cfg.seed, cfg.games, cfg.skip_prob, cfg.units) == (50, 1, 0.2, "harvesters")
    assert demo_config(plan, tmp_path / "x").skip_prob == 0.0
    folder = tmp_path / "L"
    run(LeagueConfig(str(p), str(folder), verbose=False))
    state = load_state(folder)
    assert state.stage == "done"
    assert [m["name"] for m in state.members if m["kind"] == "bc"] == ["bc-s4", "bc-s7"]
    backend = LocalBackend()
    assert backend.dataset_matches(plan, folder / "demos-1", 1)
    assert not backend.dataset_matches(plan, folder / "demos-1")  # withheld commands: not the plain demos
    assert not backend.dataset_matches(plan, folder / "demos", 1)
    for name, seed in (("bc-s4", 4), ("bc-s7", 7)):
        summary = json.loads((folder / name / "summary.json").read_text())
        assert summary["extra_data"] == [str(folder / "demos-1")]
        assert torch.load(folder / name / "final.pt", weights_only=False)["meta"]["seed"] == seed
        assert (folder / "games" / name / "results.jsonl").is_file()  # each member played its gauntlet
    assert state.start in ("bc-s4", "bc-s7")
    a, b = _weights(folder / "bc-s4" / "final.pt"), _weights(folder / "bc-s7" / "final.pt")
    assert any(not torch.equal(a[k], b[k]) for k in a)  # two seeds, two networks
    # a BC run in its own process trains the network this process would
    alone = bc_config(plan, [folder / "demos", folder / "demos-1"], tmp_path / "alone", 7)
    ckpt = LocalBackend(verbose=False).train_bc(plan, [folder / "demos", folder / "demos-1"], [(7, tmp_path / "alone")])
    assert alone.seed == 7 and ckpt == [tmp_path / "alone" / "final.pt"]
    c = _weights(ckpt[0])
    assert all(torch.equal(b[k], c[k]) for k in b)

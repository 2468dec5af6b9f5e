import json
import os
import subprocess

import pytest

from beclone.league.plan import load_plan
from beclone.league.report import status_text
from beclone.league.run import SELF, League, LeagueConfig, best_start, run
from beclone.league.state import LeagueStateError, load_state
from tests.league.fake_backend import FakeBackend, Killed

PLAN = """
[league]
name = "tiny"
maps = ["4x4/baseTwoWorkersMaxResources4x4.xml"]
generations = 2
seed = 7
[demos]
experts = ["Harvester"]
games = 2
[a2c]
num_envs = 4
chunk_steps = 100
[pool]
scripted = ["Idle", "WorkerRush"]
[snapshots]
every_steps = 300
[evaluation]
games = 4
[exploiter]
enabled = true
steps = 150
"""


@pytest.fixture
def plan_file(tmp_path):
    p = tmp_path / "league.toml"
    p.write_text(PLAN)
    return p


def comparable(folder):
    d = load_state(folder).to_dict()
    d.pop("elapsed_s")
    return d


def results(folder):
    return sorted((folder / "games" / "results.jsonl").read_text().splitlines())


def test_a_league_runs_its_stages_in_order(plan_file, tmp_path):
    folder = tmp_path / "L"
    state = run(LeagueConfig(str(plan_file), str(folder), verbose=False), FakeBackend())
    assert state.stage == "done" and state.generation == 2
    names = [m["name"] for m in state.members]
    assert names == ["Idle", "WorkerRush", "bc", "main-g1", "exploiter-g1", "main-g2", "exploiter-g2"]
    g2 = next(m for m in state.members if m["name"] == "main-g2")
    assert g2["parent"] == "main-g1" and g2["step"] == 600 and g2["role"] == "main"
    # every_steps = 300 with chunks of 100: three main chunks per generation; the exploiter 100 + 50 per generation
    main_chunks = [h for h in state.history if h["role"] == "main"]
    ex_chunks = [h for h in state.history if h["role"] == "exploiter"]
    assert [h["steps"] for h in main_chunks] == [100, 200, 300, 400, 500, 600]
    assert [h["steps"] for h in ex_chunks] == [100, 150, 250, 300]
    assert all(sum(h["opponents"].values()) == 4 for h in state.history)
    # the exploiter only ever meets main snapshots, and resets to the BC weights after its snapshot
    assert all(set(h["opponents"]) <= {"main-g1", "main-g2"} for h in ex_chunks)
    assert state.learners["exploiter"].checkpoint == "bc/final.pt"
    # snapshot files exist and the pool names only complete files
    for m in state.members:
        if m["checkpoint"]:
            assert (folder / m["checkpoint"]).is_file()
    # ratings after bc, each main snapshot and each exploiter snapshot
    assert [r["after"] for r in state.ratings] == ["bc", "main-g1", "exploiter-g1", "main-g2", "exploiter-g2"]
    assert (folder / "plan.toml").read_text() == PLAN
    assert json.loads((folder / "plan.json").read_text())["league"]["name"] == "tiny"
    assert not (folder / ".lock").exists()
    # at most two working checkpoints per learner are kept
    assert len(list((folder / "learners" / "main").glob("chunk-*.pt"))) <= 2
    # payoff: self-play games are never counted
    assert all(SELF not in pair[:2] for pair in state.payoff["pairs"])


KILLS = [
    ("collect_demos", 1, "before"),
    ("collect_demos", 1, "after"),
    ("train_bc", 1, "before"),
    ("train_bc", 1, "after"),
    ("evaluate", 1, "after"),  # bc_eval, mid-gauntlet
    ("train", 1, "before"),
    ("train", 2, "after"),  # checkpoint written, state not yet
    ("train", 3, "after"),  # the chunk that triggers the snapshot
    ("evaluate", 2, "before"),  # main-g1's gauntlet
    ("evaluate", 2, "after"),
    ("train", 5, "after"),  # an exploiter chunk
    ("evaluate", 3, "after"),  # exploiter-g1's gauntlet
    ("train", 8, "before"),  # generation 2
]


@pytest.mark.parametrize("kill_at", KILLS, ids=["-".join(map(str, k)) for k in KILLS])
def test_resume_after_a_kill_matches_an_uninterrupted_league(plan_file, tmp_path, kill_at):
    ref = tmp_path / "ref"
    run(LeagueConfig(str(plan_file), str(ref), verbose=False), FakeBackend())

    folder = tmp_path / "killed"
    with pytest.raises(Killed):
        run(LeagueConfig(str(plan_file), str(folder), verbose=False), FakeBackend(kill_at))
    # a hard kill leaves its lock behind, naming a process that no longer exists
    dead = subprocess.Popen(["true"])
    dead.wait()
    (folder / ".lock").write_text(str(dead.pid))
    state = run(LeagueConfig(str(plan_file), str(folder), verbose=False), FakeBackend())
    assert state.stage == "done"
    assert comparable(folder) == comparable(ref)
    assert results(folder) == results(ref)


def test_a_kill_while_writing_the_state_leaves_the_old_state(plan_file, tmp_path, monkeypatch):
    folder = tmp_path / "L"
    plan = load_plan(plan_file)
    league = League(plan, folder, FakeBackend())
    real_replace = os.replace
    writes = {"n": 0}

    def flaky_replace(src, dst):
        if str(dst).endswith("league.json"):
            writes["n"] += 1
            if writes["n"] == 4:
                raise Killed("during os.replace")
        real_replace(src, dst)

    monkeypatch.setattr(os, "replace", flaky_replace)
    with pytest.raises(Killed):
        league.run()
    monkeypatch.setattr(os, "replace", real_replace)
    before = load_state(folder)  # still a complete, readable state
    assert before.stage in ("bc_eval", "train")
    assert not list(folder.glob(".league.json.*"))  # no temporary file left behind
    state = run(LeagueConfig(str(plan_file), str(folder), verbose=False), FakeBackend())
    ref = tmp_path / "ref"
    run(LeagueConfig(str(plan_file), str(ref), verbose=False), FakeBackend())
    assert state.stage == "done" and comparable(folder) == comparable(ref)


def test_a_matching_dataset_is_reused(plan_file, tmp_path):
    shared = tmp_path / "shared-demos"
    backend = FakeBackend()
    backend.collect_demos(load_plan(plan_file), shared)
    plan2 = tmp_path / "reuse.toml"
    plan2.write_text(PLAN.replace("games = 2", f'games = 2\ndataset = "{shared}"'))
    backend = FakeBackend()
    run(LeagueConfig(str(plan2), str(tmp_path / "L"), verbose=False), backend)
    assert "collect_demos" not in backend.calls
    assert load_state(tmp_path / "L").dataset == str(shared.resolve())
    # a dataset of other settings is not reused
    plan3 = tmp_path / "other.toml"
    plan3.write_text(PLAN.replace("games = 2", f'games = 3\ndataset = "{shared}"'))
    backend = FakeBackend()
    run(LeagueConfig(str(plan3), str(tmp_path / "M"), verbose=False), backend)
    assert backend.calls["collect_demos"] == 1


def test_another_plan_in_the_same_folder_is_refused_but_a_longer_budget_extends(plan_file, tmp_path):
    folder = tmp_path / "L"
    run(LeagueConfig(str(plan_file), str(folder), verbose=False), FakeBackend())
    other = tmp_path / "other.toml"
    other.write_text(PLAN.replace("every_steps = 300", "every_steps = 200"))
    with pytest.raises(LeagueStateError, match="another plan"):
        run(LeagueConfig(str(other), str(folder), verbose=False), FakeBackend())
    longer = tmp_path / "longer.toml"
    longer.write_text(PLAN.replace("generations = 2", "generations = 3"))
    assert load_state(folder).stage == "done"
    # run again with the same plan: nothing to do
    backend = FakeBackend()
    run(LeagueConfig(str(plan_file), str(folder), verbose=False), backend)
    assert backend.calls == {}
    # a done league with more generations allowed goes on from where it stopped
    state = run(LeagueConfig(str(longer), str(folder), verbose=False), FakeBackend())
    assert state.stage == "done" and "main-g3" in [m["name"] for m in state.members]


def test_a_live_lock_is_refused(plan_file, tmp_path):
    folder = tmp_path / "L"
    folder.mkdir()
    sleeper = subprocess.Popen(["sleep", "30"])
    try:
        (folder / ".lock").write_text(str(sleeper.pid))
        with pytest.raises(LeagueStateError, match="another league run"):
            run(LeagueConfig(str(plan_file), str(folder), verbose=False), FakeBackend())
    finally:
        sleeper.kill()
        sleeper.wait()


def test_time_budget_freezes_what_was_trained(plan_file, tmp_path):
    p = tmp_path / "timed.toml"
    p.write_text(PLAN.replace("generations = 2", "generations = 50\ntotal_steps = 450"))
    state = run(LeagueConfig(str(p), str(tmp_path / "L"), verbose=False), FakeBackend())
    names = [m["name"] for m in state.members]
    # 300 steps -> main-g1; 150 more reach the budget -> main-g2 frozen early, then done
    assert "main-g2" in names and "main-g3" not in names
    assert state.learners["main"].steps == 500


def test_a_setting_added_with_a_default_does_not_orphan_a_league(plan_file, tmp_path):
    folder = tmp_path / "L"
    run(LeagueConfig(str(plan_file), str(folder), verbose=False), FakeBackend())
    state = load_state(folder)
    del state.plan["a2c"]["seat_swap"]  # as written before that setting existed
    state.identity = "from-older-code"
    state.save(folder)
    longer = tmp_path / "longer.toml"
    longer.write_text(PLAN.replace("generations = 2", "generations = 3"))
    state = run(LeagueConfig(str(longer), str(folder), verbose=False), FakeBackend())
    assert state.stage == "done" and "main-g3" in [m["name"] for m in state.members]


DAGGER_PLAN = PLAN.replace("[a2c]", "[bc]\ndagger_rounds = 2\ndagger_games = 1\n[a2c]")


@pytest.fixture
def dagger_plan(tmp_path):
    p = tmp_path / "dagger.toml"
    p.write_text(DAGGER_PLAN)
    return p


def test_dagger_rounds_join_the_pool_and_the_best_one_is_the_start(dagger_plan, tmp_path):
    folder = tmp_path / "L"
    # bc has strength 0.5; round 1's network 1.5 beats both scripted bots every game, round 2's 0.5 never beats WorkerRush
    backend = FakeBackend(dagger_strengths=(1.5, 0.5))
    state = run(LeagueConfig(str(dagger_plan), str(folder), verbose=False), backend)
    assert backend.calls["train_dagger"] == 2 and backend.calls["train_bc"] == 1
    names = [m["name"] for m in state.members]
    assert names[:5] == ["Idle", "WorkerRush", "bc", "bc-d1", "bc-d2"]
    d1, d2 = (next(m for m in state.members if m["name"] == n) for n in ("bc-d1", "bc-d2"))
    assert (d1["kind"], d1["parent"], d1["checkpoint"]) == ("bc", "bc", "bc-dagger-1/bc/final.pt")
    assert (d2["parent"], d2["checkpoint"]) == ("bc-d1", "bc-dagger-2/bc/final.pt")
    # each BC member played its gauntlet; the second round's network meets the first
    assert [r["after"] for r in state.ratings][:3] == ["bc", "bc-d1", "bc-d2"]
    assert state.scores["bc-d1"] == {"Idle": 1.0, "WorkerRush": 1.0, "bc": 1.0}
    assert state.scores["bc-d2"]["WorkerRush"] == 0.0 and set(state.scores["bc-d2"]) == {
        "Idle",
        "WorkerRush",
        "bc",
        "bc-d1",
    }
    # the learners start from round 1's network, the exploiter returns to it, the first snapshot descends from it
    assert state.start == "bc-d1" and state.bc_checkpoint == "bc-dagger-1/bc/final.pt"
    assert state.learners["exploiter"].checkpoint == "bc-dagger-1/bc/final.pt"
    g1 = next(m for m in state.members if m["name"] == "main-g1")
    assert g1["parent"] == "bc-d1"
    assert [h["steps"] for h in state.history if h["role"] == "main"][:1] == [100]


def test_without_evaluation_the_last_dagger_round_is_the_start(tmp_path):
    p = tmp_path / "noeval.toml"
    p.write_text(DAGGER_PLAN.replace("[evaluation]\ngames = 4", "[evaluation]\ngames = 4\nbc = false"))
    state = run(LeagueConfig(str(p), str(tmp_path / "L"), verbose=False), FakeBackend(dagger_strengths=(1.5, 0.5)))
    assert state.start == "bc-d2" and "bc-d1" not in state.scores


DAGGER_KILLS = [
    ("train_dagger", 1, "before"),
    ("train_dagger", 1, "after"),  # round 1's network written, not yet in the pool
    ("evaluate", 2, "after"),  # bc-d1's gauntlet, half-way
    ("train_dagger", 2, "after"),
    ("evaluate", 3, "before"),  # bc-d2's gauntlet
    ("train", 1, "before"),  # the first chunk from the chosen start
]


@pytest.mark.parametrize("kill_at", DAGGER_KILLS, ids=["-".join(map(str, k)) for k in DAGGER_KILLS])
def test_resume_after_a_kill_in_a_dagger_round(dagger_plan, tmp_path, kill_at):
    ref = tmp_path / "ref"
    run(LeagueConfig(str(dagger_plan), str(ref), verbose=False), FakeBackend(dagger_strengths=(1.5, 0.5)))
    folder = tmp_path / "killed"
    with pytest.raises(Killed):
        run(LeagueConfig(str(dagger_plan), str(folder), verbose=False), FakeBackend(kill_at, (1.5, 0.5)))
    (folder / ".lock").unlink(missing_ok=True)
    state = run(LeagueConfig(str(dagger_plan), str(folder), verbose=False), FakeBackend(dagger_strengths=(1.5, 0.5)))
    assert state.stage == "done" and state.start == "bc-d1"
    assert comparable(folder) == comparable(ref)
    assert results(folder) == results(ref)


@pytest.mark.parametrize(
    ("scores", "ratings", "expected"),
    [
        # the highest lowest score against a scripted bot wins, even with a lower rating
        ({"a": {"X": 1.0, "Y": 0.4}, "b": {"X": 0.6, "Y": 0.6}}, {"a": 900, "b": 100}, "b"),
        # equal lowest score: the higher rating
        ({"a": {"X": 0.5, "Y": 1.0}, "b": {"X": 0.5, "Y": 0.9}}, {"a": 100, "b": 300}, "b"),
        # equal on both: the later candidate; no ratings count as equal
        ({"a": {"X": 1.0, "Y": 1.0}, "b": {"X": 1.0, "Y": 1.0}}, {"a": 10, "b": 10}, "b"),
        ({"a": {"X": 1.0, "Y": 1.0}, "b": {"X": 1.0, "Y": 1.0}}, {}, "b"),
        # a rating beats no rating
        ({"a": {"X": 1.0}, "b": {"X": 1.0}}, {"a": -50}, "a"),
        # scores against learned members do not count; an unevaluated candidate ranks below an evaluated one
        ({"a": {"X": 0.9, "Y": 0.9, "b": 0.0}, "b": {"X": 0.8, "Y": 0.95, "a": 1.0}}, {}, "a"),
        ({"a": {"X": 0.1, "Y": 0.1}}, {}, "a"),
        ({}, {}, "b"),
    ],
)
def test_best_start(scores, ratings, expected):
    assert best_start(["a", "b"], scores, ["X", "Y"], ratings) == expected


def test_a_changed_map_limit_in_the_same_folder_is_refused(tmp_path):
    own = PLAN.replace(
        'maps = ["4x4/baseTwoWorkersMaxResources4x4.xml"]',
        'maps = ["4x4/baseTwoWorkersMaxResources4x4.xml", { path = "4x4/basesWorkers4x4.xml", max_cycles = 900 }]',
    )
    first = tmp_path / "own.toml"
    first.write_text(own)
    folder = tmp_path / "L"
    run(LeagueConfig(str(first), str(folder), verbose=False), FakeBackend())
    # the stored plan keeps the map's limit
    assert load_state(folder).plan["league"]["maps"][1] == {"path": "4x4/basesWorkers4x4.xml", "max_cycles": 900}
    for changed in (
        own.replace("max_cycles = 900", "max_cycles = 800"),
        own.replace('{ path = "4x4/basesWorkers4x4.xml", max_cycles = 900 }', '"4x4/basesWorkers4x4.xml"'),
    ):
        other = tmp_path / "other.toml"
        other.write_text(changed)
        with pytest.raises(LeagueStateError, match="another plan"):
            run(LeagueConfig(str(other), str(folder), verbose=False), FakeBackend())
    # the same limits again: nothing to do
    backend = FakeBackend()
    run(LeagueConfig(str(first), str(folder), verbose=False), backend)
    assert backend.calls == {}


def test_a_league_without_generations_ends_with_its_bc_members(tmp_path):
    # no A2C: the league ends after its last DAgger round, with the champion's rule's start chosen, and a plan
    # with generations later goes on from there into A2C
    p = tmp_path / "bc-only.toml"
    p.write_text(DAGGER_PLAN.replace("generations = 2", "generations = 0"))
    folder = tmp_path / "L"
    backend = FakeBackend(dagger_strengths=(1.5, 0.5))
    state = run(LeagueConfig(str(p), str(folder), verbose=False), backend)
    assert state.stage == "done" and state.generation == 0
    assert "train" not in backend.calls and backend.calls["train_dagger"] == 2
    assert [m["name"] for m in state.members] == ["Idle", "WorkerRush", "bc", "bc-d1", "bc-d2"]
    assert [r["after"] for r in state.ratings] == ["bc", "bc-d1", "bc-d2"]
    assert state.start == "bc-d1" and state.learners["main"].steps == 0
    # no learner draws opponents: the status shows no opponent mix
    assert "opponent mix" not in status_text(folder)
    longer = tmp_path / "longer.toml"
    longer.write_text(DAGGER_PLAN.replace("generations = 2", "generations = 1"))
    backend = FakeBackend(dagger_strengths=(1.5, 0.5))
    state = run(LeagueConfig(str(longer), str(folder), verbose=False), backend)
    assert "train_dagger" not in backend.calls and backend.calls["train"] >= 1
    assert state.stage == "done" and "main-g1" in [m["name"] for m in state.members]
    assert "opponent mix of main" in status_text(folder)


SEEDS = PLAN.replace("games = 2", "games = 2\nextra = [{ seed = 20 }, { seed = 30, games = 1 }]").replace(
    "[a2c]", "[bc]\nseeds = [3, 5, 9]\nworkers = 2\n[a2c]"
)


def test_extra_datasets_and_bc_seeds_make_one_member_each_and_the_best_is_the_start(tmp_path):
    p = tmp_path / "seeds.toml"
    p.write_text(SEEDS)
    folder = tmp_path / "L"
    backend = FakeBackend(bc_strengths={3: 0.4, 5: 0.7, 9: 0.6})
    state = run(LeagueConfig(str(p), str(folder), verbose=False), backend)
    assert state.stage == "done"
    assert backend.calls["collect_demos"] == 3 and backend.calls["train_bc"] == 1
    # BC trains on the demonstrations and both extra datasets, each recorded to its own settings
    assert backend.bc_datasets == [folder / "demos", folder / "demos-1", folder / "demos-2"]
    assert json.loads((folder / "demos-2" / "manifest.json").read_text())["games"] == 1
    bcs = [m for m in state.members if m["kind"] == "bc"]
    assert [(m["name"], m["checkpoint"]) for m in bcs] == [(f"bc-s{s}", f"bc-s{s}/final.pt") for s in (3, 5, 9)]
    assert {"bc-s3", "bc-s5", "bc-s9"} <= set(state.scores)  # every member played its gauntlet
    assert state.start == "bc-s5" and state.bc_checkpoint == "bc-s5/final.pt"
    assert [r["after"] for r in state.ratings][:3] == ["bc-s3", "bc-s5", "bc-s9"]
    # run again: nothing is recorded or trained again
    again = FakeBackend(bc_strengths={3: 0.4, 5: 0.7, 9: 0.6})
    run(LeagueConfig(str(p), str(folder), verbose=False), again)
    assert "collect_demos" not in again.calls and "train_bc" not in again.calls


@pytest.mark.parametrize(
    "kill_at",
    [("collect_demos", 2, "after"), ("collect_demos", 3, "before"), ("train_bc", 1, "after"), ("evaluate", 2, "after")],
)
def test_a_league_with_extra_datasets_and_bc_seeds_resumes_as_if_never_killed(tmp_path, kill_at):
    p = tmp_path / "seeds.toml"
    p.write_text(SEEDS)
    strengths = {3: 0.4, 5: 0.7, 9: 0.6}
    ref = tmp_path / "ref"
    run(LeagueConfig(str(p), str(ref), verbose=False), FakeBackend(bc_strengths=strengths))
    folder = tmp_path / "killed"
    with pytest.raises(Killed):
        run(LeagueConfig(str(p), str(folder), verbose=False), FakeBackend(kill_at, bc_strengths=strengths))
    (folder / ".lock").unlink(missing_ok=True)
    state = run(LeagueConfig(str(p), str(folder), verbose=False), FakeBackend(bc_strengths=strengths))
    assert state.stage == "done"
    assert comparable(folder) == comparable(ref)
    assert results(folder) == results(ref)

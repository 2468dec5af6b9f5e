"""benchmarks/agent.py: a packaged agent against its league's bots, greedy and sampled, distinct games counted."""

from beclone.league.export import export_agent
from beclone.match import play_match
from beclone.policy import make_policy
from benchmarks import agent as bench


def test_the_benchmark_counts_games_per_seat_and_distinct_digests(tiny_league, tmp_path, capsys):
    folder = export_agent(tiny_league, "Tiny-4x4", "0123abc", out=tmp_path)
    out = tmp_path / "evaluation.txt"
    args = ["Tiny-4x4", "--root", str(tmp_path), "--games", "4", "--workers", "0", "--out", str(out)]
    assert bench.main(args) == 0
    text = capsys.readouterr().out
    assert out.read_text() == text
    lines = text.splitlines()
    assert lines[0] == "$ python benchmarks/agent.py " + " ".join(args)
    man = __import__("json").loads((folder / "agent.json").read_text())
    assert f"weights model.pt sha256 {man['model_sha256']}" in text and "trained at commit 0123abc" in text
    assert "## greedy: its most likely actions; 4 games" in text and "## sampled:" in text
    greedy = lines[lines.index(next(x for x in lines if x.startswith("## greedy"))) :]
    rows = [r.split() for r in greedy if r.startswith("Idle ")][:3]
    # seat, games, distinct: against Idle every seed is the same greedy game from each seat
    assert [[r[1], r[2], r[-1]] for r in rows] == [["0", "2", "1"], ["1", "2", "1"], ["both", "4", "2"]]
    assert lines[-1] == "faults: 0"


def test_a_digest_is_the_same_for_the_same_game_and_differs_for_another():
    def digest(p0, p1, seed):
        m = bench.Match("8x8/basesWorkers8x8.xml", (make_policy(p0), make_policy(p1)), max_cycles=300, seed=seed)
        r = m.play()
        return r.digest, r

    a, ra = digest("WorkerRush", "Random", 1)
    b, _ = digest("WorkerRush", "Random", 1)
    c, _ = digest("WorkerRush", "Random", 2)
    d, _ = digest("WorkerRush", "Idle", 1)
    e, _ = digest("WorkerRush", "Idle", 2)
    assert a == b and a != c and d == e != a  # Idle makes every seed the same game
    plain = play_match(
        "8x8/basesWorkers8x8.xml", make_policy("WorkerRush"), make_policy("Random"), max_cycles=300, seed=1
    )
    assert (plain.winner, plain.cycles) == (ra.winner, ra.cycles)  # recording the digest changes nothing


def test_bad_arguments_exit_2(capsys):
    assert bench.main(["NoSuchAgent", "--games", "2"]) == 2
    assert "no packaged agent named 'NoSuchAgent'" in capsys.readouterr().err
    for bad in (["X", "--games", "3"], ["X", "--modes", "greedy,fast"], ["X", "--records", "no/such/dir/g.jsonl"]):
        try:
            bench.main(bad)
        except SystemExit as e:
            assert e.code == 2
        else:
            raise AssertionError(bad)


def test_unseen_maps_are_reported_apart_and_openings_make_each_seed_its_own_game(tiny_league, tmp_path, capsys):
    export_agent(tiny_league, "Tiny-4x4", "0123abc", out=tmp_path)
    args = ["Tiny-4x4", "--root", str(tmp_path), "--games", "4", "--workers", "0", "--modes", "greedy"]
    args += ["--opening", "6", "--unseen-maps", "4x4/basesWorkers4x4.xml"]
    assert bench.main(args) == 0
    text = capsys.readouterr().out
    assert "maps it never trained on: 4x4/basesWorkers4x4.xml; every game opens with 6 cycles" in text
    lines = text.splitlines()
    trained = lines.index("### maps it trained on: 4x4/baseTwoWorkersMaxResources4x4.xml")
    unseen = lines.index("### maps it never trained on: 4x4/basesWorkers4x4.xml")
    assert trained < unseen
    idle_trained = next(r.split() for r in lines[trained:unseen] if r.startswith("Idle ") and " both " in r)
    idle_unseen = next(r.split() for r in lines[unseen:] if r.startswith("Idle ") and " both " in r)
    # four seeds, four games: the random openings part the greedy games against Idle
    assert idle_trained[2] == "4" and idle_trained[-1] == "4" and idle_unseen[-1] == "4"
    # a map the agent trained on cannot be called unseen
    bad = [
        "Tiny-4x4",
        "--root",
        str(tmp_path),
        "--games",
        "2",
        "--unseen-maps",
        "4x4/baseTwoWorkersMaxResources4x4.xml",
    ]
    assert bench.main(bad) == 2
    assert "is one of league.maps" in capsys.readouterr().err


def test_a_spec_with_spaces_is_one_word_of_the_table():
    bot = "NaiveMCTS(iterations=20, time_budget=0)"
    rec = {"mode": "greedy", "bot": bot, "outcome": "win", "digest": "d"}
    lines = bench.table([rec | {"seat": 0}, rec | {"seat": 1, "outcome": "draw", "digest": "e"}], [bot], "greedy")
    assert bench.bot_label(bot) == "NaiveMCTS(iterations=20,time_budget=0)"
    assert lines[3].split() == [bench.bot_label(bot), "both", "2", "1", "1", "0", "50.0", "75.0", "2"]
    assert len({len(line) for line in lines}) == 1  # the columns line up past a long name


def test_every_map_is_played_to_its_own_cycle_limit(tiny_league, tmp_path):
    folder = export_agent(tiny_league, "Tiny-4x4", "0123abc", out=tmp_path)
    plan = folder / "plan.toml"
    text = plan.read_text()
    assert "[evaluation]" in text
    # an unseen map with its own limit, as a plan's { path, max_cycles } table gives it
    plan.write_text(
        text.replace(
            "[evaluation]", '[evaluation]\nunseen_maps = [{ path = "4x4/basesWorkers4x4.xml", max_cycles = 77 }]'
        )
    )
    tasks, info = bench.tasks_for("Tiny-4x4", 2, ["greedy"], str(tmp_path))
    limits = {t["map"]: t["max_cycles"] for t in tasks}
    own = limits.pop("4x4/basesWorkers4x4.xml")
    assert own == 77 and set(limits.values()) == {info["manifest"]["max_cycles"]} != {77}
    assert (
        bench.cycle_limits(info["limits"])
        == f"max {info['manifest']['max_cycles']} cycles (4x4/basesWorkers4x4.xml 77)"
    )
    assert bench.cycle_limits({"a": 5, "b": 5}) == "max 5 cycles"


def test_pool_specs_with_arguments_play_and_a_bad_one_stops_before_any_game(tiny_league, tmp_path, capsys):
    folder = export_agent(tiny_league, "Tiny-4x4", "0123abc", out=tmp_path)
    plan = folder / "plan.toml"
    text = plan.read_text()
    assert 'scripted = ["Idle"]' in text
    plan.write_text(
        text.replace('scripted = ["Idle"]', 'scripted = ["Idle", "NaiveMCTS(iterations=2, time_budget=0)"]')
    )
    args = ["Tiny-4x4", "--root", str(tmp_path), "--games", "2", "--workers", "0", "--modes", "greedy"]
    assert bench.main([*args, "--unseen-maps", "none"]) == 0
    out = capsys.readouterr().out
    assert sum(line.split()[:2] == ["NaiveMCTS(iterations=2,time_budget=0)", "both"] for line in out.splitlines()) == 1
    plan.write_text(text.replace('scripted = ["Idle"]', 'scripted = ["Idle", "NaiveMCTS(bogus=1)"]'))
    assert bench.main([*args, "--unseen-maps", "none", "--out", str(tmp_path / "eval.txt")]) == 2
    err = capsys.readouterr().err
    assert str(plan) in err and "pool.scripted entry 'NaiveMCTS(bogus=1)'" in err and "bogus" in err
    assert not (tmp_path / "eval.txt").exists()


def test_per_map_table_gives_each_pair_and_the_lowest_win_rate():
    recs = [
        {"mode": "greedy", "bot": "Idle", "map": "8x8/a.xml", "outcome": "win"},
        {"mode": "greedy", "bot": "Idle", "map": "8x8/a.xml", "outcome": "win"},
        {"mode": "greedy", "bot": "Idle", "map": "b.xml", "outcome": "draw"},
        {"mode": "greedy", "bot": "Idle", "map": "b.xml", "outcome": "win"},
        {"mode": "greedy", "bot": "WorkerRush", "map": "8x8/a.xml", "outcome": "loss"},
        {"mode": "greedy", "bot": "WorkerRush", "map": "8x8/a.xml", "outcome": "win"},
        {"mode": "sampled", "bot": "WorkerRush", "map": "b.xml", "outcome": "loss"},
    ]
    lines = bench.per_map_table(recs, ["Idle", "WorkerRush"], ["8x8/a.xml", "b.xml"], "greedy")
    assert lines[0].split() == ["bot", "a", "b"]
    assert lines[1].split() == ["Idle", "100%", "2-0-0", "50%", "1-1-0"]
    assert lines[2].split() == ["WorkerRush", "50%", "1-0-1", "-"]  # no greedy game on b
    assert lines[-1] == (
        "lowest win rate: 50% (Idle on b, WorkerRush on a); "
        "pairs of bot and map won in at least 90% of their games: 1 of 3"
    )


def test_records_rebuild_the_report_and_other_weights_are_refused(tiny_league, tmp_path, capsys):
    import json

    folder = export_agent(tiny_league, "Tiny-4x4", "0123abc", out=tmp_path)
    recs = tmp_path / "games.jsonl"
    args = ["Tiny-4x4", "--root", str(tmp_path), "--games", "2", "--workers", "0", "--modes", "greedy"]
    args += ["--unseen-maps", "4x4/basesWorkers4x4.xml", "--records", str(recs)]
    assert bench.main(args) == 0
    text = capsys.readouterr().out
    lines = text.splitlines()
    assert lines.count("#### per map: win % and W-D-L") == 2  # one per map group
    assert sum(line.startswith("lowest win rate: ") for line in lines) == 2
    rows = [json.loads(x) for x in recs.read_text().splitlines()]
    assert rows[0]["command"] == ["python", "benchmarks/agent.py", *args] and rows[0]["games"] == len(rows) - 1 == 4
    assert {(r["map"], r["seat"]) for r in rows[1:]} == {
        (m, s) for m in ("4x4/baseTwoWorkersMaxResources4x4.xml", "4x4/basesWorkers4x4.xml") for s in (0, 1)
    }
    again = ["Tiny-4x4", "--root", str(tmp_path), "--from-records", str(recs)]
    assert bench.main(again) == 0
    rebuilt = capsys.readouterr().out.splitlines()
    assert rebuilt[0] == lines[0] and rebuilt[1].startswith("(this report rebuilt from its games' records: ")
    assert rebuilt[2:] == lines[1:]  # the same report, game for game
    # records of other weights, a broken line, a bot the plan does not play: one error each, naming file and field
    head = rows[0] | {"model_sha256": "0" * 64}
    for body, expected in (
        ([head, *rows[1:]], "line 1: field 'model_sha256'"),
        ([rows[0], *rows[1:3]], "line 1: field 'games' is 4, but the file has 2"),
        ([rows[0], *rows[1:4], rows[4] | {"bot": "LightRush"}], "line 5: field 'bot' is 'LightRush'"),
    ):
        recs.write_text("\n".join(json.dumps(r) for r in body) + "\n")
        assert bench.main(again) == 2
        err = capsys.readouterr().err
        assert str(recs) in err and expected in err, err
    recs.write_text(recs.read_text() + "{not json\n")
    assert bench.main(again) == 2
    assert "line 6: expected one JSON object" in capsys.readouterr().err
    assert (folder / "model.pt").exists()

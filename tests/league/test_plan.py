import dataclasses

import pytest

from beclone.errors import BecloneError
from beclone.league.plan import PlanError, load_plan, parse_plan

MINIMAL = """
[league]
name = "t"
maps = ["4x4/baseTwoWorkersMaxResources4x4.xml"]
[demos]
experts = ["WorkerRush"]
[pool]
scripted = ["Idle", "WorkerRush"]
[snapshots]
every_steps = 100
"""


def write(tmp_path, text):
    p = tmp_path / "plan.toml"
    p.write_text(text)
    return p


def test_minimal_plan_gets_documented_defaults(tmp_path):
    plan = load_plan(write(tmp_path, MINIMAL))
    assert plan.league.maps == ("4x4/baseTwoWorkersMaxResources4x4.xml",)
    assert plan.league.payoff_decay == 0.99
    assert plan.demos.opponents == ("Idle",)
    assert (plan.mix.self_play, plan.mix.pfsp, plan.mix.scripted) == (0.35, 0.5, 0.15)
    assert plan.mix.weighting == "hard" and plan.mix.hard_power == 2.0
    assert plan.a2c.representation == "global"
    assert plan.eval_max_cycles == plan.league.max_cycles == 2000
    assert plan.exploiter.enabled is False
    with pytest.raises(AttributeError):
        plan.league.seed = 3  # frozen


def test_identity_ignores_budget_only(tmp_path):
    a = load_plan(write(tmp_path, MINIMAL))
    b = load_plan(write(tmp_path, MINIMAL.replace('name = "t"', 'name = "t"\ngenerations = 9\ntime_limit_s = 60')))
    c = load_plan(write(tmp_path, MINIMAL.replace("every_steps = 100", "every_steps = 200")))
    assert a.identity() == b.identity() != c.identity()


def test_a_plan_may_have_no_generations_and_opponents_with_their_own_games(tmp_path):
    # no A2C: no snapshot settings are needed; opponent_games is kept, and shapes the plan's identity
    text = MINIMAL.replace('name = "t"', 'name = "t"\ngenerations = 0').replace("[snapshots]\nevery_steps = 100\n", "")
    plan = load_plan(write(tmp_path, text))
    assert plan.league.generations == 0 and plan.demos.opponent_games == {}
    own = load_plan(
        write(
            tmp_path,
            text.replace('experts = ["WorkerRush"]', 'experts = ["WorkerRush"]\nopponent_games = { Idle = 3 }'),
        )
    )
    assert own.demos.opponent_games == {"Idle": 3} and own.identity() != plan.identity()
    assert parse_plan(own.to_dict(), "stored").to_dict() == own.to_dict()
    assert "opponent_games" in own.to_dict()["demos"]


def test_round_trip_through_dict(tmp_path):
    plan = load_plan(write(tmp_path, MINIMAL))
    again = parse_plan(plan.to_dict(), "stored")
    assert again.to_dict() == plan.to_dict()


@pytest.mark.parametrize(
    "edit, message",
    [
        (("[pool]", "[pool]\nbogus = 1"), "pool] has unknown key 'bogus'"),
        (("[snapshots]", "[wat]\n[snapshots]"), "unknown table [wat]"),
        (('maps = ["4x4/baseTwoWorkersMaxResources4x4.xml"]', "maps = 3"), "league.maps: expected a list"),
        (('name = "t"', 'name = "t"\nseed = "x"'), "league.seed: expected an integer"),
        (("[pool]", "[mix]\nweighting = 'soft'\n[pool]"), "mix.weighting must be one of"),
        (("[pool]", "[mix]\nself_play = 0\npfsp = 0\nscripted = 0\n[pool]"), "must not all be 0"),
        (("[pool]", "[mix]\nscripted_weights = {LightRush = 1}\n[pool]"), "not in pool.scripted"),
        (("every_steps = 100", "window = 5"), "no snapshot is ever taken"),
        (("every_steps = 100", "every_steps = 100\nmin_steps = 50\nmax_steps = 10"), "below snapshots.min_steps"),
        (("[pool]", "[evaluation]\ngames = 3\n[pool]"), "evaluation.games must be an even number"),
        (("[pool]", "[bc]\ndagger_rounds = -1\n[pool]"), "bc.dagger_rounds must be 0 or more"),
        (
            ("[pool]", "[bc]\ndagger_games = 2\ndagger_greedy_games = 3\n[pool]"),
            "bc.dagger_greedy_games must be between 0",
        ),
        (
            ("[pool]", "[bc]\ndagger_max_cycles = -5\n[pool]"),
            "bc.dagger_max_cycles must be 0 (none) or positive, got -5",
        ),
        (("[pool]", "[bc]\ndagger_epochs = -1\n[pool]"), "bc.dagger_epochs must be 0 (none) or positive, got -1"),
        (("[pool]", "[bc]\ndagger_epochs = 1.5\n[pool]"), "bc.dagger_epochs: expected an integer"),
        (
            ("[pool]", "[bc]\noptions = { type_balance = -0.5 }\n[pool]"),
            "bc.options: field 'type_balance' is -0.5, expected a number >= 0",
        ),
        (("[pool]", "[bc]\noptions = { epochs = 0 }\n[pool]"), "bc.options: field 'epochs' is 0, expected a positive"),
        (("[pool]", "[evaluation]\ngreedy = 1\n[pool]"), "evaluation.greedy: expected"),
        (("[pool]", "[a2c]\nrepresentation = 'local'\n[pool]"), "a2c.representation must be one of"),
        (("[pool]", "[exploiter]\nenabled = true\n[pool]"), "exploiter.steps must be at least 1"),
        (('experts = ["WorkerRush"]', "games = 3"), "[demos] needs 'experts'"),
        (('name = "t"', 'name = "t"\ngenerations = -1'), "league.generations must be 0 (no A2C"),
        (
            ('experts = ["WorkerRush"]', 'experts = ["WorkerRush"]\nopponent_games = { Mayari = 4 }'),
            "demos.opponent_games names 'Mayari', which is not one of the opponents ['Idle']",
        ),
        (
            ('experts = ["WorkerRush"]', 'experts = ["WorkerRush"]\nopponent_games = { Idle = 0 }'),
            "demos.opponent_games gives 'Idle' 0 games, expected 1 or more",
        ),
        (
            ('experts = ["WorkerRush"]', 'experts = ["WorkerRush"]\nopponent_games = { Idle = "many" }'),
            "demos.opponent_games.Idle: expected an integer",
        ),
        (('experts = ["WorkerRush"]', 'experts = ["WorkerRush"]\nextra = 3'), "demos.extra: expected a list of tables"),
        (
            ('experts = ["WorkerRush"]', 'experts = ["WorkerRush"]\nextra = [{ games = 2 }]'),
            "demos.extra[0] needs 'seed'",
        ),
        (
            ('experts = ["WorkerRush"]', 'experts = ["WorkerRush"]\nextra = [{ seed = 1, gamez = 2 }]'),
            "demos.extra[0] has unknown key 'gamez'; expected one of seed, opponents, games, opponent_games, options",
        ),
        (
            ('experts = ["WorkerRush"]', 'experts = ["WorkerRush"]\nextra = [{ seed = 1 }, { seed = 2, games = 0 }]'),
            "demos.extra[1].games must be at least 1, got 0",
        ),
        (
            (
                'experts = ["WorkerRush"]',
                'experts = ["WorkerRush"]\nextra = [{ seed = 1, opponent_games = { Mayari = 2 } }]',
            ),
            "demos.extra[0].opponent_games names 'Mayari', which is not one of the opponents ['Idle']",
        ),
        (
            ('experts = ["WorkerRush"]', 'experts = ["WorkerRush"]\nextra = [{ seed = 1, options = 2 }]'),
            "demos.extra[0].options: expected a table",
        ),
        (("[pool]", "[bc]\nseeds = [1, 1]\n[pool]"), "bc.seeds must be different seeds, each 0 or more, got [1, 1]"),
        (("[pool]", '[bc]\nseeds = [1, "2"]\n[pool]'), "bc.seeds[1]: expected an integer"),
        (("[pool]", "[bc]\nseeds = [1, 2]\ndagger_rounds = 1\n[pool]"), "set one of them, not both"),
        (("[pool]", "[bc]\nworkers = 0\n[pool]"), "bc.workers must be at least 1"),
    ],
)
def test_bad_plans_name_file_and_field(tmp_path, edit, message):
    old, new = edit
    assert old in MINIMAL
    path = write(tmp_path, MINIMAL.replace(old, new, 1))
    with pytest.raises(PlanError) as e:
        load_plan(path)
    assert message in str(e.value)
    assert str(path) in str(e.value)
    assert isinstance(e.value, BecloneError)


def test_missing_file_and_bad_toml(tmp_path):
    with pytest.raises(PlanError, match="no such league plan"):
        load_plan(tmp_path / "nope.toml")
    with pytest.raises(PlanError, match="not valid TOML"):
        load_plan(write(tmp_path, "[league\n"))
    with pytest.raises(PlanError, match=r"missing table \[pool\]"):
        load_plan(write(tmp_path, MINIMAL.replace('[pool]\nscripted = ["Idle", "WorkerRush"]', "")))


MAPS_LINE = 'maps = ["4x4/baseTwoWorkersMaxResources4x4.xml"]'
TWO_MAPS = 'maps = ["4x4/baseTwoWorkersMaxResources4x4.xml", { path = "4x4/basesWorkers4x4.xml", max_cycles = 4000 }]'


def test_a_map_may_carry_its_own_cycle_limit(tmp_path):
    plan = load_plan(write(tmp_path, MINIMAL.replace(MAPS_LINE, TWO_MAPS)))
    assert plan.league.maps == ("4x4/baseTwoWorkersMaxResources4x4.xml", "4x4/basesWorkers4x4.xml")
    assert plan.maps_max_cycles() == (2000, 4000)
    assert plan.map_max_cycles("4x4/basesWorkers4x4.xml") == 4000
    assert plan.eval_map_max_cycles("4x4/baseTwoWorkersMaxResources4x4.xml") == 2000
    assert plan.eval_map_max_cycles("4x4/basesWorkers4x4.xml") == 4000
    # the stored form is the TOML's: a string, or a table for a map with its own limit
    assert plan.to_dict()["league"]["maps"] == [
        "4x4/baseTwoWorkersMaxResources4x4.xml",
        {"path": "4x4/basesWorkers4x4.xml", "max_cycles": 4000},
    ]
    again = parse_plan(plan.to_dict(), "stored")
    assert again == dataclasses.replace(plan, source="stored")
    # evaluation.max_cycles is the limit of the maps without their own, as a tournament's top-level max_cycles
    ev = MINIMAL.replace(MAPS_LINE, TWO_MAPS) + (
        '[evaluation]\nmax_cycles = 500\nunseen_maps = ["4x4/base4x4.xml", '
        '{ path = "4x4/baseTwoWorkers4x4.xml", max_cycles = 300 }]\n'
    )
    plan = load_plan(write(tmp_path, ev))
    assert plan.maps_max_cycles() == (2000, 4000)  # training games keep the league's limits
    assert [plan.eval_map_max_cycles(m) for m in (*plan.league.maps, *plan.evaluation.unseen_maps)] == [
        500,
        4000,
        500,
        300,
    ]
    assert parse_plan(plan.to_dict(), "stored").to_dict() == plan.to_dict()


def test_a_plan_without_own_limits_keeps_its_identity(tmp_path):
    plain = load_plan(write(tmp_path, MINIMAL))
    assert "map_cycles" not in plain.to_dict()["league"] and "unseen_cycles" not in plain.to_dict()["evaluation"]
    as_table = load_plan(
        write(tmp_path, MINIMAL.replace(MAPS_LINE, 'maps = [{ path = "4x4/baseTwoWorkersMaxResources4x4.xml" }]'))
    )
    assert as_table.identity() == plain.identity()  # a table without max_cycles is the plain path
    own = load_plan(
        write(
            tmp_path,
            MINIMAL.replace(
                MAPS_LINE, 'maps = [{ path = "4x4/baseTwoWorkersMaxResources4x4.xml", max_cycles = 3000 }]'
            ),
        )
    )
    other = load_plan(
        write(
            tmp_path,
            MINIMAL.replace(
                MAPS_LINE, 'maps = [{ path = "4x4/baseTwoWorkersMaxResources4x4.xml", max_cycles = 4000 }]'
            ),
        )
    )
    assert len({plain.identity(), own.identity(), other.identity()}) == 3


def test_dagger_games_may_be_capped_below_each_maps_limit(tmp_path):
    two = MINIMAL.replace(MAPS_LINE, TWO_MAPS)
    plain = load_plan(write(tmp_path, two))
    assert plain.dagger_maps_max_cycles() == plain.maps_max_cycles() == (2000, 4000)
    assert (plain.bc.dagger_max_cycles, plain.bc.dagger_epochs) == (0, 0)
    capped = load_plan(write(tmp_path, two + "[bc]\ndagger_max_cycles = 3000\ndagger_epochs = 2\n"))
    assert capped.dagger_maps_max_cycles() == (2000, 3000)  # a cap, never a longer game
    assert capped.maps_max_cycles() == (2000, 4000)  # demonstrations and the rest keep the maps' limits
    assert capped.bc.dagger_epochs == 2
    # the keys at their defaults leave the identity of plans written before them; set, they change it
    defaults = load_plan(write(tmp_path, two + "[bc]\ndagger_max_cycles = 0\ndagger_epochs = 0\n"))
    assert defaults.identity() == plain.identity()
    assert "dagger_max_cycles" in plain.to_dict()["bc"]
    cap_only = load_plan(write(tmp_path, two + "[bc]\ndagger_max_cycles = 3000\n"))
    assert len({plain.identity(), cap_only.identity(), capped.identity()}) == 3
    again = parse_plan(capped.to_dict(), "stored")
    assert again == dataclasses.replace(capped, source="stored")


@pytest.mark.parametrize(
    "maps, message",
    [
        ('["a.xml", "b.xml", { path = "c.xml", max_cycles = 0 }]', "league.maps[2].max_cycles: expected a positive"),
        ('["a.xml", { path = "c.xml", max_cycles = "4000" }]', "league.maps[1].max_cycles: expected a positive"),
        ('["a.xml", { path = "c.xml", max_cycles = true }]', "league.maps[1].max_cycles: expected a positive"),
        ("[{ max_cycles = 4000 }]", "league.maps[0].path: expected a map name or file path"),
        ('[{ path = "", max_cycles = 4000 }]', "league.maps[0].path: expected a map name or file path"),
        ('[{ path = "a.xml", cycles = 4000 }]', "league.maps[0].cycles: unknown key"),
        ('["a.xml", 3]', "league.maps[1]: expected a map path or a { path, max_cycles } table"),
        ('["a.xml", { path = "a.xml", max_cycles = 10 }]', "league.maps[1].path: 'a.xml' is listed twice"),
        ("3", "league.maps: expected a list of map paths or"),
    ],
)
def test_bad_map_entries_name_file_field_and_expectation(tmp_path, maps, message):
    path = write(tmp_path, MINIMAL.replace(MAPS_LINE, f"maps = {maps}"))
    with pytest.raises(PlanError) as e:
        load_plan(path)
    assert f"{path}: " in str(e.value) and message in str(e.value)


def test_bad_unseen_map_entries_are_refused_too(tmp_path):
    text = (
        MINIMAL
        + '[evaluation]\nunseen_maps = ["4x4/base4x4.xml", { path = "4x4/baseTwoWorkers4x4.xml", max_cycles = -5 }]\n'
    )
    path = write(tmp_path, text)
    with pytest.raises(
        PlanError, match=r"evaluation.unseen_maps\[1\].max_cycles: expected a positive number of cycles, got -5"
    ):
        load_plan(path)
    # and the hidden fields are no keys of the plan
    path = write(tmp_path, MINIMAL.replace(MAPS_LINE, MAPS_LINE + "\nmap_cycles = [5]"))
    with pytest.raises(PlanError, match="unknown key 'map_cycles'"):
        load_plan(path)


# ------------------------------------------------------------ map lists, pinned word for word
def _plan_with(league_maps=None, unseen=None):
    import tomllib

    data = tomllib.loads(MINIMAL)
    if league_maps is not None:
        data["league"]["maps"] = league_maps
    if unseen is not None:
        data["evaluation"] = {"unseen_maps": unseen}
    return parse_plan(data, "p.toml")


LIST_EXPECTED = 'a list of map paths or { path = "...", max_cycles = N } tables'


@pytest.mark.parametrize(
    "maps, message",
    [
        (3, f"p.toml: league.maps: expected {LIST_EXPECTED} (a path plays to the league's max_cycles), got 3"),
        ([], "p.toml: league.maps must name at least one map"),
        ([3], "p.toml: league.maps[0]: expected a map path or a { path, max_cycles } table, got 3"),
        (
            [{"path": "a.xml", "z": 1, "cycles": 2}],
            "p.toml: league.maps[0].cycles: unknown key; a map table has only path and max_cycles",
        ),
        ([{"max_cycles": 4}], "p.toml: league.maps[0].path: expected a map name or file path, got None"),
        ([{"path": " "}], "p.toml: league.maps[0].path: expected a map name or file path, got ' '"),
        (
            ["a.xml", {"path": "b.xml", "max_cycles": 0}],
            "p.toml: league.maps[1].max_cycles: expected a positive number of cycles, got 0",
        ),
        (
            [{"path": "b.xml", "max_cycles": "9"}],
            "p.toml: league.maps[0].max_cycles: expected a positive number of cycles, got '9'",
        ),
        (
            [{"path": "b.xml", "max_cycles": True}],
            "p.toml: league.maps[0].max_cycles: expected a positive number of cycles, got True",
        ),
        (["a.xml", " a.xml "], "p.toml: league.maps[1].path: 'a.xml' is listed twice; name each map once"),
        (["b", "a", "b", "a"], "p.toml: league.maps[2].path: 'b' is listed twice; name each map once"),
        # a repeat is refused where it stands, before a later bad entry
        (["a", "a", 3], "p.toml: league.maps[1].path: 'a' is listed twice; name each map once"),
    ],
)
def test_league_map_list_errors_word_for_word(maps, message):
    with pytest.raises(PlanError) as e:
        _plan_with(league_maps=maps)
    assert str(e.value) == message


def test_unseen_map_list_errors_word_for_word():
    with pytest.raises(PlanError) as e:
        _plan_with(unseen=3)
    assert (
        str(e.value)
        == f"p.toml: evaluation.unseen_maps: expected {LIST_EXPECTED} (a path plays to the evaluation's limit), got 3"
    )
    with pytest.raises(PlanError) as e:
        _plan_with(unseen=["u.xml", "u.xml"])
    assert str(e.value) == "p.toml: evaluation.unseen_maps[1].path: 'u.xml' is listed twice; name each map once"


def test_map_list_results():
    plan = _plan_with(league_maps=[" a.xml ", {"path": "b.xml", "max_cycles": 7}], unseen=[])
    assert plan.league.maps == ("a.xml", "b.xml") and plan.league.map_cycles == (0, 7)
    assert plan.evaluation.unseen_maps == () and plan.evaluation.unseen_cycles == ()
    # a map without its own limit keeps none (0): it plays to the league's
    plan = _plan_with(league_maps=["a.xml", {"path": "b.xml"}])
    assert plan.league.map_cycles == () and plan.maps_max_cycles() == (2000, 2000)
    # one path or one table stand for a list of one
    assert _plan_with(league_maps="a.xml").league.maps == ("a.xml",)
    one = _plan_with(league_maps={"path": "a.xml", "max_cycles": 5}).league
    assert one.maps == ("a.xml",) and one.map_cycles == (5,)
    unseen = _plan_with(unseen=["u.xml", {"path": "v.xml", "max_cycles": 9}]).evaluation
    assert unseen.unseen_maps == ("u.xml", "v.xml") and unseen.unseen_cycles == (0, 9)


def test_map_paths_are_kept_as_written(tmp_path):
    # a plan names maps as written (shipped names or paths from the current folder), even
    # when a file of that name lies beside the plan
    (tmp_path / "a.xml").write_text("<x/>")
    plan = load_plan(write(tmp_path, MINIMAL.replace(MAPS_LINE, 'maps = ["a.xml"]')))
    assert plan.league.maps == ("a.xml",)


def test_a2c_maps_name_league_maps_and_leave_the_identity_of_plans_without_them(tmp_path):
    two = MINIMAL.replace(MAPS_LINE, 'maps = ["4x4/baseTwoWorkersMaxResources4x4.xml", "4x4/basesWorkers4x4.xml"]')
    plain = load_plan(write(tmp_path, two))
    assert plain.a2c.maps == () and plain.a2c_maps() == plain.league.maps
    one = load_plan(write(tmp_path, two + '[a2c]\nmaps = ["4x4/basesWorkers4x4.xml"]\n'))
    assert one.a2c_maps() == ("4x4/basesWorkers4x4.xml",) and one.league.maps == plain.league.maps
    assert one.identity() != plain.identity()
    assert parse_plan(one.to_dict(), "stored").a2c_maps() == one.a2c_maps()
    with pytest.raises(PlanError, match=r"a2c\.maps\[0\]: '8x8/basesWorkers8x8A.xml' is not one of league.maps"):
        load_plan(write(tmp_path, two + '[a2c]\nmaps = ["8x8/basesWorkers8x8A.xml"]\n'))
    with pytest.raises(PlanError, match="a2c.maps names a map twice"):
        load_plan(write(tmp_path, two + '[a2c]\nmaps = ["4x4/basesWorkers4x4.xml", "4x4/basesWorkers4x4.xml"]\n'))


def test_a_shipped_plan_without_a2c_maps_keeps_the_identity_its_league_recorded():
    import json
    from pathlib import Path

    agent = json.loads(Path("results/agent-evaluation/competition-clone-bc/agent.json").read_text())
    assert load_plan("tournaments/league-competition-clone.toml").identity() == agent["league"]["identity"]


def test_extra_demonstrations_and_bc_seeds(tmp_path):
    base = MINIMAL.replace('experts = ["WorkerRush"]', 'experts = ["WorkerRush"]\nopponents = ["Idle", "WorkerRush"]')
    plan = load_plan(write(tmp_path, base))
    assert plan.demos.extra == () and plan.bc.seeds == () and plan.bc.workers == 1
    assert plan.bc_runs() == [("bc", 0)]
    text = base.replace(
        'opponents = ["Idle", "WorkerRush"]',
        'opponents = ["Idle", "WorkerRush"]\ngames = 4\n'
        'extra = [{ seed = 9 }, { seed = 10, opponents = ["Idle"], games = 1, options = { skip_prob = 0.1 } }]',
    ).replace("[pool]", "[bc]\nseeds = [3, 1]\nworkers = 2\n[pool]")
    extra = load_plan(write(tmp_path, text))
    # every key filled in: the table's own, else [demos]'s
    assert extra.demos.extra == (
        {"seed": 9, "opponents": ["Idle", "WorkerRush"], "games": 4, "opponent_games": {}, "options": {}},
        {"seed": 10, "opponents": ["Idle"], "games": 1, "opponent_games": {}, "options": {"skip_prob": 0.1}},
    )
    assert extra.bc_runs() == [("bc-s3", 3), ("bc-s1", 1)]
    assert parse_plan(extra.to_dict(), "stored").to_dict() == extra.to_dict()
    # the datasets and the seeds shape the league; how many BC runs train at once does not
    fewer = load_plan(write(tmp_path, text.replace("workers = 2", "workers = 1")))
    assert (
        fewer.identity()
        == extra.identity()
        != load_plan(write(tmp_path, base.replace("[pool]", "[bc]\n[pool]"))).identity()
    )
    assert load_plan(write(tmp_path, text.replace("seed = 9", "seed = 8"))).identity() != extra.identity()
    assert load_plan(write(tmp_path, text.replace("seeds = [3, 1]", "seeds = [3]"))).identity() != extra.identity()

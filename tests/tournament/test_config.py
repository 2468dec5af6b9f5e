import dataclasses
from pathlib import Path

import pytest

from beclone.tournament.config import ConfigError, load_config, parse_config, with_overrides

ROOT = Path(__file__).resolve().parents[2]


def _raw(**over):
    raw = {
        "participants": ["Idle", {"name": "B", "spec": "Idle", "kwargs": {"seed": 3}}],
        "maps": ["8x8/basesWorkers8x8.xml"],
    }
    raw.update(over)
    return raw


def test_defaults_and_shorthands():
    cfg = parse_config(_raw(), "t.toml")
    assert cfg.name == "t"
    assert [p.name for p in cfg.participants] == ["Idle", "B"]
    assert cfg.participants[1].kwargs == {"seed": 3}
    assert cfg.maps[0].max_cycles == 3000 and cfg.maps[0].label == "basesWorkers8x8"
    assert cfg.games == 2 and cfg.rounds == 1 and cfg.time_budget is None
    assert cfg.format == "round-robin" and cfg.utt == 2 and cfg.conflicts == "cancel-both"


@pytest.mark.parametrize(
    "over, field",
    [
        ({"games": 3}, "games"),
        ({"games": 0}, "games"),
        ({"format": "swiss"}, "format"),
        ({"utt": 7}, "utt"),
        ({"conflicts": "random"}, "conflicts"),
        ({"partial": "yes"}, "partial"),
        ({"bogus": 1}, "bogus"),
        ({"participants": []}, "participants"),
        ({"participants": ["Idle", "Idle"]}, "participants"),
        ({"participants": [{"name": "x"}, "Idle"]}, "participants[0].spec"),
        ({"participants": [{"spec": "Idle", "kw": {}}, "B"]}, "participants[0].kw"),
        ({"maps": [{"path": "8x8/basesWorkers8x8.xml", "max_cycles": 0}]}, "maps[0].max_cycles"),
        ({"format": "gauntlet"}, "gauntlet"),
        ({"format": "gauntlet", "gauntlet": "nobody"}, "gauntlet"),
        ({"gauntlet": "Idle"}, "gauntlet"),
        ({"game_timeout_s": 0}, "game_timeout_s"),
        ({"time_budget_ms": -1}, "time_budget_ms"),
    ],
)
def test_errors_name_file_and_field(over, field):
    with pytest.raises(ConfigError) as e:
        parse_config(_raw(**over), "bad.toml")
    msg = str(e.value)
    assert msg.startswith("bad.toml: ") and repr(field) in msg


def test_load_errors(tmp_path):
    with pytest.raises(ConfigError, match="no such tournament file"):
        load_config(tmp_path / "missing.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("name = \n")
    with pytest.raises(ConfigError, match="not valid TOML"):
        load_config(bad)


def test_file_specs_are_relative_to_the_tournament_file(tmp_path):
    (tmp_path / "bot.py").write_text("")
    f = tmp_path / "t.toml"
    f.write_text('participants = ["Idle", "bot.py:Bot"]\nmaps = ["8x8/basesWorkers8x8.xml"]\n')
    cfg = load_config(f)
    assert cfg.participants[1].spec == f"{tmp_path / 'bot.py'}:Bot"
    assert cfg.participants[1].name == "bot.py:Bot"


def test_overrides():
    cfg = parse_config(
        _raw(maps=[{"path": "8x8/basesWorkers8x8.xml", "max_cycles": 700}, "4x4/basesWorkers4x4.xml"]), "t.toml"
    )
    o = with_overrides(cfg, maps=["basesWorkers8x8"], games=4, seed=9, time_budget_ms=50)
    assert [m.max_cycles for m in o.maps] == [700] and o.games == 4 and o.seed == 9 and o.time_budget == 0.05
    o = with_overrides(cfg, max_cycles=123, participants=["B", "WorkerRush"])
    assert {m.max_cycles for m in o.maps} == {123}
    assert [(p.name, p.spec) for p in o.participants] == [("B", "Idle"), ("WorkerRush", "WorkerRush")]
    assert with_overrides(cfg) is cfg
    with pytest.raises(ConfigError, match="--games"):
        with_overrides(cfg, games=5)


def test_roundtrip_dict():
    cfg = parse_config(_raw(), "t.toml")
    assert type(cfg).from_dict(cfg.to_dict()) == cfg
    assert dataclasses.is_dataclass(cfg)


@pytest.mark.parametrize("name", ["scripted.toml", "paper.toml"])
def test_shipped_files_parse(name):
    cfg = load_config(ROOT / "tournaments" / name)
    assert len(cfg.participants) >= 3 and cfg.maps


# ------------------------------------------------------------ map lists, pinned word for word


@pytest.mark.parametrize(
    "maps, message",
    [
        (None, "t.toml: field 'maps': expected a non-empty list of map paths or [[maps]] tables"),
        (3, "t.toml: field 'maps': expected a non-empty list of map paths or [[maps]] tables, got 3"),
        ([], "t.toml: field 'maps': expected a non-empty list of map paths or [[maps]] tables, got []"),
        (
            {"path": "a.xml"},
            "t.toml: field 'maps': expected a non-empty list of map paths or [[maps]] tables, got {'path': 'a.xml'}",
        ),
        ([3], "t.toml: field 'maps[0]': expected a map path or a table with path (and optional max_cycles), got 3"),
        (
            [{"path": "a.xml", "z": 1, "cycles": 2}],
            "t.toml: field 'maps[0].cycles': expected only the keys path and max_cycles",
        ),
        ([{"max_cycles": 4}], "t.toml: field 'maps[0].path': expected a map name or file path"),
        ([{"path": " "}], "t.toml: field 'maps[0].path': expected a map name or file path, got ' '"),
        (
            ["a.xml", {"path": "b.xml", "max_cycles": 0}],
            "t.toml: field 'maps[1].max_cycles': expected an integer >= 1, got 0",
        ),
        ([{"path": "b.xml", "max_cycles": "9"}], "t.toml: field 'maps[0].max_cycles': expected an integer, got '9'"),
        ([{"path": "b.xml", "max_cycles": True}], "t.toml: field 'maps[0].max_cycles': expected an integer, got True"),
        (["a.xml", " a.xml "], "t.toml: field 'maps': expected each map once; 'a.xml' repeats"),
        (["b", "a", "b", "a"], "t.toml: field 'maps': expected each map once; 'a' repeats"),
        # repeats are looked for once every entry is read
        (
            ["a", "a", 3],
            "t.toml: field 'maps[2]': expected a map path or a table with path (and optional max_cycles), got 3",
        ),
    ],
)
def test_map_list_errors_word_for_word(maps, message):
    raw = _raw(maps=maps)
    if maps is None:
        del raw["maps"]
    with pytest.raises(ConfigError) as e:
        parse_config(raw, "t.toml")
    assert str(e.value) == message


def test_map_list_results(tmp_path):
    cfg = parse_config(_raw(maps=[" a.xml ", {"path": "b.xml", "max_cycles": 7}], max_cycles=500), "t.toml")
    assert [(m.path, m.max_cycles) for m in cfg.maps] == [("a.xml", 500), ("b.xml", 7)]
    assert [(m.path, m.max_cycles) for m in parse_config(_raw(maps="a.xml"), "t.toml").maps] == [("a.xml", 3000)]
    # a relative path is the tournament file's neighbour when that file exists, else kept as written
    (tmp_path / "here.xml").write_text("<x/>")
    cfg = parse_config(_raw(maps=["here.xml", "8x8/basesWorkers8x8.xml"]), "t.toml", tmp_path)
    assert [m.path for m in cfg.maps] == [str(tmp_path / "here.xml"), "8x8/basesWorkers8x8.xml"]
    # repeats are found among the resolved paths
    with pytest.raises(ConfigError) as e:
        parse_config(_raw(maps=["here.xml", str(tmp_path / "here.xml")]), "t.toml", tmp_path)
    assert str(e.value) == f"t.toml: field 'maps': expected each map once; {str(tmp_path / 'here.xml')!r} repeats"

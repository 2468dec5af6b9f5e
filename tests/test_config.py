import argparse
from dataclasses import dataclass, field

import pytest

from beclone.config import (
    ConfigError,
    MapEntry,
    add_config_arguments,
    add_config_file_argument,
    config_from_args,
    field_docs,
    from_table,
    load_toml,
    parse_map_list,
    split_list,
)


@dataclass(frozen=True)
class Inner:
    #: Learning rate.
    lr: float = 0.1


@dataclass(frozen=True)
class Sample:
    #: How many games
    #: each player plays.
    games: int = 3
    #: Map names.
    maps: tuple[str, ...] = ("4x4",)
    fast: bool = False
    inner: Inner = field(default_factory=Inner)


@dataclass(frozen=True)
class EmptyLists:
    limits: tuple[int, ...] = ()
    names: tuple[str, ...] = ()


def test_an_empty_list_default_parses_as_its_annotated_type():
    p = argparse.ArgumentParser()
    add_config_arguments(p, EmptyLists)
    args = p.parse_args(["--limits", "3000,3000,4000", "--names", "a,b"])
    assert config_from_args(EmptyLists, args) == EmptyLists(limits=(3000, 3000, 4000), names=("a", "b"))
    with pytest.raises(SystemExit):
        p.parse_args(["--limits", "3000,x"])


def test_field_docs_are_the_comments_above_the_fields():
    assert field_docs(Sample) == {"games": "How many games each player plays.", "maps": "Map names."}


def test_options_carry_the_docs_and_parse_back():
    p = argparse.ArgumentParser()
    add_config_file_argument(p)
    add_config_arguments(p, Sample)
    assert "How many games each player plays. (default: 3)" in " ".join(p.format_help().split())
    args = p.parse_args(["--games", "5", "--maps", "6x6,8x8", "--fast"])
    assert config_from_args(Sample, args) == Sample(games=5, maps=("6x6", "8x8"), fast=True)


def test_a_config_file_is_checked_field_by_field(tmp_path):
    f = tmp_path / "s.toml"
    f.write_text('games = 7\nmaps = ["8x8"]\n[inner]\nlr = 1\n')
    cfg = from_table(Sample, load_toml(f), str(f))
    assert cfg == Sample(games=7, maps=("8x8",), inner=Inner(lr=1.0))
    p = argparse.ArgumentParser()
    add_config_file_argument(p)
    add_config_arguments(p, Sample)
    # options given win over the file
    assert config_from_args(Sample, p.parse_args(["--config", str(f), "--games", "2"])).games == 2
    with pytest.raises(ConfigError, match=r"s.toml: field 'games' is 'ten', expected an integer"):
        from_table(Sample, {"games": "ten"}, str(f))
    with pytest.raises(ConfigError, match=r"field 'game' is unknown; expected one of fast, games, inner, maps"):
        from_table(Sample, {"game": 1}, str(f))
    with pytest.raises(ConfigError, match=r"s.toml \[inner\]: field 'lr' is 'x', expected a number"):
        from_table(Sample, {"inner": {"lr": "x"}}, str(f))
    with pytest.raises(ConfigError, match="expected a list of a string"):
        from_table(Sample, {"maps": [1]}, str(f))


def test_unreadable_toml_files(tmp_path):
    with pytest.raises(ConfigError, match="no such plan file"):
        load_toml(tmp_path / "none.toml", "plan")
    bad = tmp_path / "bad.toml"
    bad.write_text("games = = 3")
    with pytest.raises(ConfigError, match="not valid TOML"):
        load_toml(bad)
    bad.write_bytes(b"\xff\xfe")
    with pytest.raises(ConfigError, match="not a UTF-8 text file"):
        load_toml(bad)
    with pytest.raises(ConfigError, match="is a folder"):
        load_toml(tmp_path)


def test_the_learning_commands_take_a_config_file(tmp_path, capsys):
    from beclone.cli import main

    f = tmp_path / "a2c.toml"
    f.write_text('steps = "many"\n')
    assert main(["a2c", "--config", str(f), "--out", str(tmp_path / "a")]) == 2
    assert "a2c.toml: field 'steps' is 'many', expected an integer" in capsys.readouterr().err


class Refused(Exception):
    pass


def _fail(problem, at, got):
    return Refused(problem, at, got)


def _problem(value, **kw):
    with pytest.raises(Refused) as e:
        parse_map_list(value, _fail, **kw)
    return e.value.args


def test_map_lists_read_paths_and_tables():
    assert parse_map_list([" a.xml ", {"path": "b.xml", "max_cycles": 7}, {"path": "c.xml"}], _fail) == (
        MapEntry("a.xml", 0),
        MapEntry("b.xml", 7),
        MapEntry("c.xml", 0),
    )
    assert parse_map_list("8x8/x.xml", _fail, default_cycles=300) == (MapEntry("8x8/x.xml", 300),)
    assert MapEntry("8x8/x.xml", 0).label == "x"


def test_map_list_problems_name_the_field_below_the_list():
    assert _problem(3) == ("list", "", 3)
    assert _problem([]) == ("list", "", [])
    assert _problem({"path": "a"}) == ("list", "", {"path": "a"})
    assert _problem(["a", 4]) == ("entry", "[1]", 4)
    assert _problem([{"path": "a", "y": 1, "x": 2}]) == ("key", "[0].x", "x")
    assert _problem([{"max_cycles": 3}]) == ("path", "[0].path", None)
    assert _problem([{"path": "  "}]) == ("path", "[0].path", "  ")
    for bad in (0, -1, True, "9", 2.5):
        assert _problem(["a", {"path": "b", "max_cycles": bad}]) == ("cycles", "[1].max_cycles", bad)


def test_map_list_options_are_where_files_differ(tmp_path):
    # one table, an empty list
    assert parse_map_list({"path": "a", "max_cycles": 2}, _fail, one_table=True) == (MapEntry("a", 2),)
    assert parse_map_list([], _fail, allow_empty=True) == ()
    # repeats: at the second entry as it is read, or once all are read (the first in sorted order)
    assert _problem(["b", "a", "b", "a"], repeats="entry") == ("twice", "[2].path", "b")
    assert _problem(["b", "a", "b", "a"]) == ("twice", "", "a")
    assert _problem(["a", "a", 3], repeats="entry") == ("twice", "[1].path", "a")
    assert _problem(["a", "a", 3]) == ("entry", "[2]", 3)
    # base: a relative path naming a file there becomes that file's path; others stay as written
    (tmp_path / "m.xml").write_text("<x/>")
    got = parse_map_list(["m.xml", "8x8/none.xml", str(tmp_path / "m2.xml")], _fail, base=tmp_path)
    assert [m.path for m in got] == [str(tmp_path / "m.xml"), "8x8/none.xml", str(tmp_path / "m2.xml")]
    assert parse_map_list(["m.xml"], _fail)[0].path == "m.xml"
    assert _problem(["m.xml", str(tmp_path / "m.xml")], base=tmp_path) == ("twice", "", str(tmp_path / "m.xml"))


def test_a_list_splits_at_the_commas_outside_brackets_and_quotes():
    assert split_list(" Idle, CompetitionExpert(alarm=1, hold=True),,WorkerRush ") == [
        "Idle",
        "CompetitionExpert(alarm=1, hold=True)",
        "WorkerRush",
    ]
    assert split_list("A(x=[1, 2], y={'a': 1}), B(name='p,q'), C") == ["A(x=[1, 2], y={'a': 1})", "B(name='p,q')", "C"]
    assert split_list("") == []
    assert split_list("maps/O'Brien.xml,maps/b.xml") == ["maps/O'Brien.xml", "maps/b.xml"]  # a quote outside brackets


def test_a_list_field_takes_policy_specs_with_several_arguments():
    @dataclass(frozen=True)
    class Experts:
        #: Experts.
        experts: tuple[str, ...] = ("Idle",)

    parser = argparse.ArgumentParser()
    add_config_arguments(parser, Experts)
    args = parser.parse_args(["--experts", "CompetitionExpert(alarm=1, hold=True),WorkerRush"])
    assert config_from_args(Experts, args).experts == ("CompetitionExpert(alarm=1, hold=True)", "WorkerRush")

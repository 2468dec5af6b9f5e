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
        ({"maps": [{"path": "8x8/basesWorkers8x8.xml", "max_cycles": 0}]}, "max_cycles"),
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

"""The shipped plans are found by name from any folder; a file path always wins."""

import pytest

from beclone.league.plan import PlanError, load_plan
from beclone.plans import plans_dir, resolve_plan_path, shipped_plans
from beclone.tournament.config import ConfigError, load_config


def test_shipped_plans_are_found_from_another_folder(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert {"league-8x8.toml", "league-harvest-4x4.toml", "scripted.toml"} <= set(shipped_plans())
    for name in ("tournaments/league-8x8.toml", "league-8x8.toml", "league-8x8"):
        assert resolve_plan_path(name) == plans_dir() / "league-8x8.toml"
    plan = load_plan("tournaments/league-8x8.toml")
    assert plan.league.name == "8x8" and plan.source == str(plans_dir() / "league-8x8.toml")
    assert load_config("tournaments/scripted.toml").name == load_config("scripted").name


def test_a_file_path_wins_over_a_shipped_plan(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "tournaments").mkdir()
    mine = tmp_path / "tournaments" / "league-8x8.toml"
    mine.write_text((plans_dir() / "league-8x8.toml").read_text().replace('name = "8x8"', 'name = "mine"'))
    assert resolve_plan_path("tournaments/league-8x8.toml") == mine.relative_to(tmp_path)
    assert load_plan("tournaments/league-8x8.toml").league.name == "mine"


def test_a_missing_plan_is_one_clear_error(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(PlanError, match=r"no-such\.toml: no such league plan \(the shipped plans: .*league-8x8\.toml"):
        load_plan("no-such.toml")
    with pytest.raises(ConfigError, match="no such tournament file"):
        load_config("elsewhere/scripted.toml")

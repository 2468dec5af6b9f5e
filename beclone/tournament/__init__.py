"""Tournaments: schedule, runner, results store, ratings and reports.

==============  ===============================================================
 config.py       tournament TOML files -> frozen :class:`TournamentConfig`
 schedule.py     pairings, seats, seeds and deterministic match ids
 game.py         one game to its record (:func:`play_game`)
 executors.py    where games run: this process, worker processes, Ray
 runner.py       the whole phase (:func:`run_tournament`)
 results.py      the append-only ``results.jsonl`` store
 ratings.py      batch Bradley-Terry/Elo ratings with 95% intervals
 summary.py      standings, crosstables, distinct games and ratings from the records
 report.py       their rendering: ``report.md``, ``report.html``, the crosstable heatmap
==============  ===============================================================

The names below are importable from this package; each is loaded on first use,
so importing the package itself costs nothing.
"""

from __future__ import annotations

import importlib
from typing import Any

_EXPORTS = {
    "TournamentConfig": "config",
    "Participant": "config",
    "MapEntry": "config",
    "ConfigError": "config",
    "load_config": "config",
    "parse_config": "config",
    "with_overrides": "config",
    "GameSpec": "schedule",
    "build_schedule": "schedule",
    "play_game": "game",
    "run_tournament": "runner",
    "make_executor": "executors",
    "TournamentRun": "runner",
    "ResultStore": "results",
    "read_results": "results",
    "games_for_rating": "results",
    "score": "results",
    "Ratings": "ratings",
    "fit_ratings": "ratings",
    "win_probability": "ratings",
    "expected_score": "ratings",
    "summarize": "summary",
    "write_reports": "report",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'beclone.tournament' has no attribute {name!r}")
    return getattr(importlib.import_module(f"beclone.tournament.{module}"), name)

"""Tournaments: schedule, runner, results store, ratings and reports."""

"""Leagues: plans, the opponent pool, opponent sampling, snapshots and stages."""

"""Batch Bradley-Terry ratings on the Elo scale, with 95% intervals; numpy only.

The model: participant ``i`` scores against ``j`` with expected value

    P(i beats j) = 1 / (1 + 10 ** ((r_j - r_i) / 400))

and a draw counts as half a win and half a loss. :func:`fit_ratings` finds the
maximum a posteriori ratings over *all* games at once (Newton's method on the
log-likelihood plus a weak Gaussian prior ``N(0, prior_sd**2)`` on every rating,
so a bot that never lost still gets a finite rating), which makes the result
independent of the order the games were played in: the games are first reduced
to integer win/draw/loss counts per pair.

Intervals come from the inverse of the negative Hessian at the optimum (the
Laplace approximation): ``rating +- 1.96 * sd``. Ratings are reported with mean 0,
or with ``anchor`` fixed at ``anchor_rating`` (then the interval of each other
participant is that of its difference to the anchor, and the anchor's is 0).

:meth:`Ratings.win_probability` gives the model's probability that one beats the
other, with the interval of the rating difference pushed through the logistic.

``fit_ratings`` takes ``(a, b, score_of_a)`` triples; ``results.games_for_rating``
makes them from result records.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np

ELO_K = math.log(10.0) / 400.0
Z95 = 1.959963984540054


def expected_score(diff: float) -> float:
    """Expected score of a player rated ``diff`` Elo above its opponent."""
    return 1.0 / (1.0 + 10.0 ** (-diff / 400.0))


@dataclass(frozen=True)
class Ratings:
    """Fitted ratings: ``rating[name]``, ``ci95[name]`` (half-width) and the covariance."""

    names: tuple[str, ...]
    rating: dict[str, float]
    ci95: dict[str, float]
    games: dict[str, int]
    cov: np.ndarray
    anchor: str = ""

    def _index(self, name: str) -> int:
        try:
            return self.names.index(name)
        except ValueError:
            raise KeyError(name) from None

    def diff(self, a: str, b: str) -> tuple[float, float]:
        """Rating difference a - b and its standard deviation."""
        i, j = self._index(a), self._index(b)
        var = self.cov[i, i] + self.cov[j, j] - 2.0 * self.cov[i, j]
        return self.rating[a] - self.rating[b], math.sqrt(max(var, 0.0))

    def win_probability(self, a: str, b: str) -> tuple[float, float, float]:
        """P(a beats b) under the model, and its 95% interval (low, high)."""
        d, sd = self.diff(a, b)
        return expected_score(d), expected_score(d - Z95 * sd), expected_score(d + Z95 * sd)

    def ranked(self) -> list[str]:
        """Names by rating, best first (ties by name)."""
        return sorted(self.names, key=lambda n: (-self.rating[n], n))


def win_probability(ratings: Ratings, a: str, b: str) -> tuple[float, float, float]:
    """P(a beats b) and its 95% interval; see :meth:`Ratings.win_probability`."""
    return ratings.win_probability(a, b)


def fit_ratings(
    games: Iterable[tuple[str, str, float]],
    players: Sequence[str] | None = None,
    *,
    anchor: str | None = None,
    anchor_rating: float = 0.0,
    prior_sd: float = 400.0,
    max_iter: int = 100,
) -> Ratings:
    """Fit Bradley-Terry/Elo ratings to ``(a, b, score_of_a)`` games (score 1, 0.5 or 0).

    ``players`` fixes the participants and their order (players without games get
    rating 0 with the prior's interval); by default it is every name seen, sorted.
    """
    counts: dict[tuple[str, str], list[int]] = {}
    seen: set[str] = set()
    for a, b, s in games:
        if a == b:
            continue
        if s not in (0, 0.5, 1):
            raise ValueError(f"score of a game must be 0, 0.5 or 1, got {s!r}")
        seen.update((a, b))
        key, won = ((a, b), s) if a < b else ((b, a), 1 - s)
        c = counts.setdefault(key, [0, 0, 0])  # wins, draws, losses of key[0]
        c[0 if won == 1 else (1 if won == 0.5 else 2)] += 1
    names = tuple(players) if players is not None else tuple(sorted(seen))
    missing = seen - set(names)
    if missing:
        raise ValueError(f"games name players not in the player list: {sorted(missing)}")
    if anchor is not None and anchor not in names:
        raise ValueError(f"anchor {anchor!r} is not one of the players")
    n = len(names)
    idx = {nm: k for k, nm in enumerate(names)}
    pairs = sorted(counts)
    ii = np.array([idx[a] for a, _ in pairs], dtype=np.int64)
    jj = np.array([idx[b] for _, b in pairs], dtype=np.int64)
    cnt = np.array([counts[k] for k in pairs], dtype=np.float64).reshape(-1, 3)
    total = cnt.sum(axis=1)
    points = cnt[:, 0] + 0.5 * cnt[:, 1]  # points of pairs' first player
    inv_var = 1.0 / (prior_sd * prior_sd)

    r = np.zeros(n)
    hess = -inv_var * np.eye(n)
    for _ in range(max_iter):
        p = 1.0 / (1.0 + np.exp(-ELO_K * (r[ii] - r[jj])))
        g = ELO_K * (points - total * p)
        grad = -inv_var * r
        np.add.at(grad, ii, g)
        np.add.at(grad, jj, -g)
        w = ELO_K * ELO_K * total * p * (1.0 - p)
        hess = -inv_var * np.eye(n)
        np.add.at(hess, (ii, ii), -w)
        np.add.at(hess, (jj, jj), -w)
        np.add.at(hess, (ii, jj), w)
        np.add.at(hess, (jj, ii), w)
        step = np.linalg.solve(hess, grad)
        r = r - step
        if np.max(np.abs(step), initial=0.0) < 1e-9:
            break
    p = 1.0 / (1.0 + np.exp(-ELO_K * (r[ii] - r[jj])))
    w = ELO_K * ELO_K * total * p * (1.0 - p)
    hess = -inv_var * np.eye(n)
    np.add.at(hess, (ii, ii), -w)
    np.add.at(hess, (jj, jj), -w)
    np.add.at(hess, (ii, jj), w)
    np.add.at(hess, (jj, ii), w)
    cov = np.linalg.inv(-hess) if n else np.zeros((0, 0))

    if anchor is not None:
        a = idx[anchor]
        shift = anchor_rating - r[a]
        # covariance of (r_i - r_anchor)
        e = np.eye(n)
        t = e - e[a][None, :]
        cov = t @ cov @ t.T
        r = r + shift
    else:
        # centre at mean 0 (the prior already puts it there up to rounding); covariance of r - mean(r)
        c = np.eye(n) - np.full((n, n), 1.0 / n) if n else np.zeros((0, 0))
        cov = c @ cov @ c.T
        r = r - r.mean() if n else r
    games_n = {nm: 0 for nm in names}
    for (a, b), c3 in counts.items():
        games_n[a] += sum(c3)
        games_n[b] += sum(c3)
    rating = {nm: float(r[k]) for k, nm in enumerate(names)}
    ci = {nm: float(Z95 * math.sqrt(max(cov[k, k], 0.0))) for k, nm in enumerate(names)}
    return Ratings(names, rating, ci, games_n, cov, anchor or "")

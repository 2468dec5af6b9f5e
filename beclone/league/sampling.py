"""The opponent mix: which member each training game is played against.

A mix is a set of branches, each with a share and a weighting of its
candidates; the probability of an opponent is the sum over branches of
``share / sum(shares) * weight / sum(weights in the branch)``. A branch with no
candidates (no snapshot yet, say) is left out and its share goes to the others
in proportion.

The main agent's branches (``[mix]`` of the plan):

==============  ======================================  ============================================
 branch          candidates                              weight of candidate c
==============  ======================================  ============================================
 ``self_play``   the learner's latest weights (frozen)   1
 ``pfsp``        past snapshots of the main agent, the   f(win_rate(learner, c)), f from ``weighting``
                 BC start and (``pfsp_scripted``) the
                 scripted members
 ``scripted``    the scripted members                    ``scripted_weights[c]`` (all 1 if empty)
==============  ======================================  ============================================

Prioritised fictitious self-play (PFSP) weightings, as in AlphaStar, where
``x`` is the learner's decayed win rate against the candidate (0.5 if they
never met):

=================  ===================  ==========================================
 name               f(x)                 favours
=================  ===================  ==========================================
 ``hard``           (1 - x) ** p         opponents the learner loses to (p = 2)
 ``var``            x * (1 - x)          opponents of about the learner's strength
 ``linear``         1 - x                a milder ``hard``
 ``linear_capped``  min(0.5, 1 - x)      all but the opponents it already beats
=================  ===================  ==========================================

When a branch's weights sum to about zero (every win rate 1.0 under ``hard``,
for example) the branch samples its candidates uniformly, never 0 / 0.

The main exploiter plays the latest main snapshot with share ``vs_main`` and
PFSP (``exploiter.weighting``) over all main snapshots otherwise.
"""

from __future__ import annotations

import random
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from beclone.league.payoff import Payoff
from beclone.league.plan import ExploiterSettings, MixSettings
from beclone.league.pool import Pool

ZERO = 1e-12


def weighting(name: str, power: float = 2.0) -> Callable[[float], float]:
    """The PFSP weighting function called ``name``."""
    if name == "hard":
        return lambda x: (1.0 - x) ** power
    if name == "var":
        return lambda x: x * (1.0 - x)
    if name == "linear":
        return lambda x: 1.0 - x
    if name == "linear_capped":
        return lambda x: min(0.5, 1.0 - x)
    raise ValueError(f"unknown PFSP weighting {name!r}; expected hard, var, linear or linear_capped")


def normalise(weights: Sequence[float]) -> list[float]:
    """Weights divided by their sum; uniform when the sum is about zero."""
    if not weights:
        return []
    total = float(sum(weights))
    if total < ZERO:
        return [1.0 / len(weights)] * len(weights)
    return [w / total for w in weights]


def pfsp(win_rates: Sequence[float], name: str = "hard", power: float = 2.0) -> list[float]:
    """PFSP probabilities of candidates whose win rates (learner against them) are given."""
    f = weighting(name, power)
    return normalise([f(x) for x in win_rates])


@dataclass(frozen=True)
class Branch:
    name: str
    share: float
    candidates: tuple[str, ...]
    probabilities: tuple[float, ...]  # within the branch, summing to 1


@dataclass(frozen=True)
class Mix:
    """The opponent distribution for one learner at one moment."""

    learner: str
    branches: tuple[Branch, ...]  # only branches with candidates, shares normalised to sum 1

    @property
    def probabilities(self) -> dict[str, float]:
        out: dict[str, float] = {}
        for b in self.branches:
            for c, p in zip(b.candidates, b.probabilities):
                out[c] = out.get(c, 0.0) + b.share * p
        return out

    def sample(self, rng: random.Random, n: int) -> list[str]:
        """``n`` opponents drawn independently with ``rng``."""
        probs = self.probabilities
        names = list(probs)
        return rng.choices(names, weights=[probs[k] for k in names], k=n)

    def to_dict(self) -> dict:
        return {
            "learner": self.learner,
            "probabilities": self.probabilities,
            "branches": [
                {"name": b.name, "share": b.share, "candidates": dict(zip(b.candidates, b.probabilities))}
                for b in self.branches
            ],
        }


def combine(learner: str, branches: Sequence[tuple[str, float, Sequence[str], Sequence[float]]]) -> Mix:
    """Build a mix from (name, share, candidates, weights) branches; empty branches give their share away."""
    live = [(n, s, tuple(c), w) for n, s, c, w in branches if c and s > 0]
    total = sum(s for _, s, _, _ in live)
    if total <= 0:
        raise ValueError(f"the opponent mix of {learner!r} has no candidates in any branch with a positive share")
    return Mix(learner, tuple(Branch(n, s / total, c, tuple(normalise(list(w)))) for n, s, c, w in live))


def main_mix(
    settings: MixSettings,
    learner: str,
    pool: Pool,
    payoff: Payoff,
    *,
    latest: str,
    max_snapshots: int = 0,
) -> Mix:
    """The main agent's mix. ``latest`` names the frozen copy of its current weights used for self-play."""
    snaps = [m.name for m in pool.snapshots("main")]
    if max_snapshots:
        snaps = snaps[-max_snapshots:]
    bc = [m.name for m in pool if m.kind == "bc"]
    scripted = [m.name for m in pool.scripted()]
    past = snaps + bc + (scripted if settings.pfsp_scripted else [])
    f = weighting(settings.weighting, settings.hard_power)
    if settings.scripted_weights:
        sw = [settings.scripted_weights.get(n, 0.0) for n in scripted]
    else:
        sw = [1.0] * len(scripted)
    return combine(
        learner,
        [
            ("self_play", settings.self_play, [latest], [1.0]),
            ("pfsp", settings.pfsp, past, [f(payoff.win_rate(learner, c)) for c in past]),
            ("scripted", settings.scripted, scripted, sw),
        ],
    )


def exploiter_mix(settings: ExploiterSettings, learner: str, pool: Pool, payoff: Payoff) -> Mix:
    """The main exploiter's mix: the latest main snapshot, and PFSP over all main snapshots."""
    snaps = [m.name for m in pool.snapshots("main")]
    if not snaps:
        raise ValueError("the main exploiter needs at least one main snapshot to play against")
    f = weighting(settings.weighting)
    return combine(
        learner,
        [
            ("vs_main", settings.vs_main, [snaps[-1]], [1.0]),
            ("pfsp", 1.0 - settings.vs_main, snaps, [f(payoff.win_rate(learner, c)) for c in snaps]),
        ],
    )

"""What the env's faces share: agent names, episode seeds and opponents given as specs or objects.

==========================  ===================================================================
 name                        what
==========================  ===================================================================
 ``AGENTS``                  the PettingZoo agent of each seat: ``player_0``, ``player_1``
 ``episode_seed(s, i, k)``   the game seed of episode ``k`` of game ``i`` of a runner reset with
                             seed ``s``: ``s + i`` for the first episode, then drawn from
                             ``(s, i, k)``; the players' seeds follow from it by
                             :func:`beclone.match.player_seed`
 ``as_policy(opponent)``     a fresh policy from a spec (``"WorkerRush"``, ``module:Class``, ...)
                             or a copy of a policy object
==========================  ===================================================================
"""

from __future__ import annotations

import numpy as np

from beclone.policy import PolicyLike, check_policy, clone_policy, make_policy

AGENTS = ("player_0", "player_1")


def episode_seed(seed: int, env: int, episode: int) -> int:
    """The seed of episode ``episode`` of game ``env`` (see the module docstring)."""
    if episode == 0:
        return (seed + env) & 0x7FFFFFFF
    return int(np.random.SeedSequence([seed & 0xFFFFFFFF, env, episode]).generate_state(1)[0]) & 0x7FFFFFFF


def as_policy(opponent: str | PolicyLike) -> PolicyLike:
    """A policy for a seat: built from a spec, or a copy of the object given (checked to be a policy)."""
    if isinstance(opponent, str):
        return make_policy(opponent)
    check_policy(opponent)
    return clone_policy(opponent)

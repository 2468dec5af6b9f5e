"""The PettingZoo face of the engine: a two-player parallel env, its representations and batched runners.

==================================  ==============================================================
 name                                what
==================================  ==============================================================
 ``parallel_env(...)``               the two-player PettingZoo ``ParallelEnv`` (``parallel.py``)
 ``env(...)``                        the same game as an AEC env (``parallel_to_aec``)
 ``representation(spec, w, h)``      a representation: "global" (the paper's, ``global_repr.py``),
                                     "gridnet" (gym-microrts's, ``gridnet.py``), or a user's own
                                     (``representations.py``: the protocol, base class and factory)
 ``VecEnv``                          N games batched for learning (``vector.py``)
 ``make_vec_env``, ``WorkerVecEnv``  the same games spread over worker processes (``workers.py``)
 ``SingleAgentEnv``                  one seat as a Gymnasium env, the other a bot (``single_agent.py``)
 ``sample_masked``, ``sample_action`` random legal actions from masks in either layout
                                     (``sampling.py``)
 ``SeatSwappedVecEnv``               vector envs side by side, the learner in both seats (``seats.py``)
 ``supersuit_vec_env``,              the parallel env through SuperSuit, and ``VecEnv`` behind
 ``SuperSuitStyleVecEnv``            SuperSuit's interface (``supersuit.py``)
==================================  ==============================================================

Underneath: ``rows.py`` keeps agent rows' observations and masks up to date
incrementally, for ``parallel_env`` and ``VecEnv`` alike; ``features.py``
writes the one-hot planes; ``rewards.py`` turns engine events into reward
components; ``spaces.py`` is the observation space, with batching fast
paths for SuperSuit and gymnasium; ``common.py`` holds what the faces share (agent names, episode
seeds, opponents). Every game is played by :class:`beclone.match.Match`.

Importing this package registers ``beclone/MicroRTS-v0`` with PettingZoo's
registry, so ``pettingzoo.make("parallel", "beclone/MicroRTS-v0", map=...)``
works; ``import beclone`` alone does not import PettingZoo.
"""

from __future__ import annotations

from typing import Any

ENV_ID = "beclone/MicroRTS-v0"

_LAZY = {
    "VecEnv": "beclone.env.vector",
    "make_vec_env": "beclone.env.workers",
    "WorkerVecEnv": "beclone.env.workers",
    "SingleAgentEnv": "beclone.env.single_agent",
    "SeatSwappedVecEnv": "beclone.env.seats",
    "sample_masked": "beclone.env.sampling",
    "sample_action": "beclone.env.sampling",
    "MaskedMultiDiscrete": "beclone.env.sampling",
    "supersuit_vec_env": "beclone.env.supersuit",
    "SuperSuitStyleVecEnv": "beclone.env.supersuit",
    "make_representation": "beclone.env.representations",
    "BaseRepresentation": "beclone.env.representations",
    "Representation": "beclone.env.representations",
}


def parallel_env(**kwargs: Any):
    """A :class:`beclone.env.parallel.MicroRTSParallelEnv` (keyword options as documented there)."""
    from beclone.env.parallel import MicroRTSParallelEnv

    return MicroRTSParallelEnv(**kwargs)


def env(**kwargs: Any):
    """The parallel env wrapped as a PettingZoo AEC env."""
    from pettingzoo.utils.conversions import parallel_to_aec

    return parallel_to_aec(parallel_env(**kwargs))


def representation(spec: Any, width: int, height: int, **options: Any):
    """The representation ``spec`` names for a ``width`` x ``height`` board (see ``representations.py``)."""
    from beclone.env.representations import make_representation

    return make_representation(spec, width, height, **options)


def __getattr__(name: str):
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'beclone.env' has no attribute {name!r}")
    import importlib

    return getattr(importlib.import_module(module), name)


def _register() -> None:
    try:
        from pettingzoo import register
        from pettingzoo.env_registry.registration import parallel_registry
    except ImportError:  # an older PettingZoo without a registry
        return
    if ENV_ID not in parallel_registry:
        register("parallel", ENV_ID, "beclone.env:parallel_env")


_register()

"""The PettingZoo face of the engine: a two-player parallel env, its representations and a batched runner.

================================  ===============================================================
 name                              what
================================  ===============================================================
 ``parallel_env(...)``             the two-player PettingZoo ``ParallelEnv`` (see ``parallel.py``)
 ``env(...)``                      the same game as an AEC env (``parallel_to_aec``)
 ``representation(...)``           a representation by name: "global" (the paper's, see
                                   ``global_repr.py``) or "gridnet" (gym-microrts's, ``gridnet.py``)
 ``VecEnv``                        N games batched for learning (``vector.py``)
 ``SingleAgentEnv``                one seat as a Gymnasium env, the other a bot (``single_agent.py``)
 ``vector.supersuit_vec_env``      copies of the parallel env through SuperSuit (``vector.py``)
 ``vector.SuperSuitStyleVecEnv``   ``VecEnv`` behind SuperSuit's vector interface (``vector.py``)
================================  ===============================================================

Importing this package registers ``beclone/MicroRTS-v0`` with PettingZoo's
registry, so ``pettingzoo.make("parallel", "beclone/MicroRTS-v0", map=...)``
works; ``import beclone`` alone does not import PettingZoo.
"""

from __future__ import annotations

from typing import Any

ENV_ID = "beclone/MicroRTS-v0"


def parallel_env(**kwargs: Any):
    """A :class:`beclone.env.parallel.MicroRTSParallelEnv` (keyword options as documented there)."""
    from beclone.env.parallel import MicroRTSParallelEnv

    return MicroRTSParallelEnv(**kwargs)


def env(**kwargs: Any):
    """The parallel env wrapped as a PettingZoo AEC env."""
    from pettingzoo.utils.conversions import parallel_to_aec

    return parallel_to_aec(parallel_env(**kwargs))


def representation(name: str, width: int, height: int, **options: Any):
    """``GlobalRepresentation`` or ``GridnetRepresentation`` by name, for a ``width`` x ``height`` board."""
    from beclone.env.vector import make_representation

    return make_representation(name, width, height, **options)


def __getattr__(name: str):
    if name == "VecEnv":
        from beclone.env.vector import VecEnv

        return VecEnv
    if name == "SingleAgentEnv":
        from beclone.env.single_agent import SingleAgentEnv

        return SingleAgentEnv
    raise AttributeError(f"module 'beclone.env' has no attribute {name!r}")


def _register() -> None:
    try:
        from pettingzoo import register
        from pettingzoo.env_registry.registration import parallel_registry
    except ImportError:  # an older PettingZoo without a registry
        return
    if ENV_ID not in parallel_registry:
        register("parallel", ENV_ID, "beclone.env:parallel_env")


_register()

"""The observation space of :func:`beclone.env.parallel_env`, with batching that costs little.

:class:`ObservationDict` is a gymnasium ``Dict`` space ``{"observation": Box
float32, "action_mask": Box int8 | Tuple}``, equal to the plain ``Dict`` of
the same subspaces, that registers its own implementations of gymnasium's
vector utilities (``iterate``, ``concatenate``, ``create_empty_array``,
``write_to_shared_memory``). Vector wrappers (SuperSuit's
``pettingzoo_env_to_vec_env_v1`` and ``concat_vec_envs_v1``, gymnasium's
vector envs) call these once or twice per agent and step; gymnasium's generic
ones go through a ``functools.singledispatch`` call and a ``np.stack`` per
subspace and row, which cost more than the copies themselves. The results are
the same: the same arrays, dtypes and shapes, ``out`` filled in place, every
batch its own copy. With the tuple mask layout the generic implementations
run (one array per action component: slow in any case).

The action space, :class:`beclone.env.sampling.MaskedMultiDiscrete`, gets the
same treatment for ``concatenate`` (SuperSuit stacks each copy's actions).
"""

from __future__ import annotations

import weakref
from collections.abc import Callable, Iterable, Iterator, Mapping
from typing import Any

import numpy as np
from gymnasium import spaces
from gymnasium.vector.utils import concatenate, create_empty_array, iterate, write_to_shared_memory

from beclone.env.sampling import MaskedMultiDiscrete

_dict_iterate = iterate.dispatch(spaces.Dict)
_dict_concatenate = concatenate.dispatch(spaces.Dict)
_dict_empty = create_empty_array.dispatch(spaces.Dict)
_dict_write = write_to_shared_memory.dispatch(spaces.Dict)
_base_concatenate = concatenate.dispatch(spaces.MultiDiscrete)
#: shared-memory array -> its numpy view (the entry goes with the array)
_shared_views: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


class ObservationDict(spaces.Dict):
    """``Dict({"observation": Box, "action_mask": mask})`` whose batching skips gymnasium's generic dispatch."""

    def __init__(self, observation: spaces.Box, action_mask: spaces.Space, seed: Any = None):
        super().__init__({"observation": observation, "action_mask": action_mask}, seed=seed)
        # the fast paths: every subspace a Box (the flat mask layout); (key, shape, dtype, size) per subspace
        self._boxes = (
            tuple((k, s.shape, s.dtype, int(np.prod(s.shape))) for k, s in self.spaces.items())
            if all(type(s) is spaces.Box for s in self.spaces.values())
            else None
        )


@iterate.register(ObservationDict)
def _iterate(space: ObservationDict, items: Mapping[str, Any]) -> Iterator[dict[str, Any]]:
    if space._boxes is None:
        return _dict_iterate(space, items)
    obs, mask = items["observation"], items["action_mask"]
    if len(obs) != len(mask):
        raise ValueError(f"iterate: {len(obs)} observations but {len(mask)} action masks")
    return iter([{"observation": obs[i], "action_mask": mask[i]} for i in range(len(obs))])


def _fill(out: np.ndarray, values: list, what: str) -> np.ndarray:
    if len(values) != len(out):
        raise ValueError(f"concatenate: {len(values)} {what} for a batch of {len(out)}")
    shape = out.shape[1:]
    for i, v in enumerate(values):
        if v.__class__ is not np.ndarray:
            v = np.asarray(v)
        if v.shape != shape:  # (np.stack's check: no broadcasting)
            raise ValueError(f"concatenate: {what} {i} has shape {v.shape}, expected {shape}")
        out[i] = v
    return out


@concatenate.register(ObservationDict)
def _concatenate(space: ObservationDict, items: Iterable, out: Mapping[str, Any]) -> dict[str, Any]:
    if space._boxes is None:
        return _dict_concatenate(space, items, out)
    items = items if isinstance(items, (list, tuple)) else list(items)
    return {key: _fill(out[key], [item[key] for item in items], key) for key, _, _, _ in space._boxes}


@create_empty_array.register(ObservationDict)
def _create_empty_array(space: ObservationDict, n: int = 1, fn: Callable = np.zeros) -> dict[str, Any]:
    if space._boxes is None or n is None:
        return _dict_empty(space, n=n, fn=fn)
    return {key: fn((n,) + shape, dtype=dtype) for key, shape, dtype, _ in space._boxes}


@write_to_shared_memory.register(ObservationDict)
def _write_to_shared_memory(
    space: ObservationDict, index: int, values: Mapping[str, Any], shared_memory: Mapping[str, Any]
) -> None:
    if space._boxes is None:
        return _dict_write(space, index, values, shared_memory)
    for key, shape, dtype, size in space._boxes:
        value = np.asarray(values[key], dtype=dtype)
        if value.shape != shape:
            raise ValueError(f"write_to_shared_memory: {key} has shape {value.shape}, expected {shape}")
        memory = shared_memory[key]
        destination = _shared_views.get(memory)
        if destination is None:  # (np.frombuffer on a ctypes array costs more than the row's copy)
            destination = _shared_views[memory] = np.frombuffer(memory.get_obj(), dtype=dtype)
        destination[index * size : (index + 1) * size] = value.reshape(-1)


@concatenate.register(MaskedMultiDiscrete)
def _concatenate_actions(space: MaskedMultiDiscrete, items: Iterable, out: np.ndarray) -> np.ndarray:
    if not isinstance(out, np.ndarray):
        return _base_concatenate(space, items, out)
    return _fill(out, items if isinstance(items, (list, tuple)) else list(items), "actions")

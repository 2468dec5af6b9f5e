"""Random legal actions from a mask in either layout, and the action space that samples them.

The env hands out an agent's mask in one of two layouts (see
:mod:`beclone.env.parallel`): ``"flat"``, one ``int8`` array of
``sum(nvec)`` entries (every component's mask, joined), or ``"tuple"``, one
``int8`` array per component (what gymnasium's ``MultiDiscrete.sample(mask=)``
takes). :func:`sample_action` takes either, :func:`sample_masked` takes a batch
of flat masks ``(rows, sum(nvec))`` and is what the vector runners and the
benchmarks use. Both draw the same way:

* when ``nvec`` repeats a block (GridNet's seven components per cell), only
  the blocks whose first component allows something are drawn, the others
  are 0 (in a GridNet mask a cell without an own idle unit allows nothing);
* a drawn block takes ``rng.random`` over its whole width at once, and each
  component takes its allowed entry with the largest draw (uniform among the
  allowed entries), or 0 when it allows none, as gymnasium does.

:class:`MaskedMultiDiscrete` is the env's action space: a gymnasium
``MultiDiscrete`` whose ``sample(mask=...)`` also takes the flat layout, so
``env.action_space(agent).sample(mask=obs[agent]["action_mask"])`` works
whichever layout the env hands out (PettingZoo's test utilities call exactly
that).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces

_BLOCK_LAYOUTS: dict[bytes, tuple[int, int, int, np.ndarray, np.uint64 | None]] = {}
_LAST_LAYOUT: list = [None]


def _block_layout(nvec: np.ndarray) -> tuple[int, int, int, np.ndarray, np.uint64 | None]:
    """``(period, block width, number of blocks, gather table, first-component bytes)`` of ``nvec``, cached.

    The gather table, ``(period, largest component)``, holds for each
    component the columns of its entries within a block, padded with the
    component's first column again (``argmax`` takes the first of equal
    values, so the padding is never picked over the entry it repeats). The last item, when the first
    component has at most 8 entries and a block at least 8, is the 8-byte
    word that keeps the first component's bytes of a block's first 8.
    """
    last = _LAST_LAYOUT[0]
    if last is not None and last[0] is nvec and not nvec.flags.writeable and nvec.base is None:
        return last[1]  # the same frozen array as last time (VecEnv.action_nvec): skip hashing it
    key = nvec.dtype.str.encode() + nvec.tobytes()
    lay = _BLOCK_LAYOUTS.get(key)
    if lay is None:
        period = len(nvec)
        for p in range(1, len(nvec)):
            if len(nvec) % p == 0 and np.array_equal(np.tile(nvec[:p], len(nvec) // p), nvec):
                period = p
                break
        block = [int(n) for n in nvec[:period]]
        width = sum(block)
        gather = np.zeros((period, max(block)), dtype=np.intp)
        start = 0
        for k, n in enumerate(block):
            gather[k, :] = start
            gather[k, :n] = np.arange(start, start + n)
            start += n
        keep = None
        if block[0] <= 8 <= width:
            keep = np.array([1] * block[0] + [0] * (8 - block[0]), dtype=bool).view(np.uint8) * np.uint8(255)
            keep = keep.view(np.uint64)[0]
        if len(_BLOCK_LAYOUTS) > 64:
            _BLOCK_LAYOUTS.clear()
        lay = _BLOCK_LAYOUTS[key] = (period, width, len(nvec) // period, gather, keep)
    _LAST_LAYOUT[0] = (nvec, lay)
    return lay


def sample_masked(rng: np.random.Generator, masks: np.ndarray, nvec: np.ndarray) -> np.ndarray:
    """Uniformly random actions allowed by flat ``masks`` ``(rows, sum(nvec))``; 0 where a component allows nothing.

    See the module docstring for how it draws; ``masks`` may be bool or int8.
    """
    masks = np.asarray(masks)
    if masks.dtype != bool:
        masks = masks.astype(bool) if masks.dtype.itemsize != 1 else masks.view(bool)
    nvec = np.asarray(nvec)
    rows = masks.shape[0]
    period, width, n_blocks, gather, keep = _block_layout(nvec)
    m = np.ascontiguousarray(masks).reshape(rows * n_blocks, width)
    if n_blocks > 1:
        if keep is not None:  # a block's first 8 bytes as one word, masked to the first component
            words = np.ndarray((rows * n_blocks,), np.uint64, m, 0, (width,))
            active = (words & keep).nonzero()[0]
        else:
            first = m[:, 0].copy()
            for k in range(1, int(nvec[0])):
                first |= m[:, k]
            active = first.nonzero()[0]
        sub = m.take(active, axis=0)
    else:
        active = None
        sub = m
    k = len(sub)
    if active is not None and k == 0:
        return np.zeros((rows, len(nvec)), dtype=np.int64)
    if k:
        # every allowed entry keeps its draw (in [0, 1)), every other one reads -1: the largest allowed draw
        # wins, and a component that allows nothing picks its first entry, 0
        drawn = np.where(sub, rng.random(sub.shape), -1.0)
        picks = drawn.take(gather, axis=1).argmax(axis=2)
    else:
        picks = np.zeros((0, period), dtype=np.int64)
    if active is None:
        return picks.reshape(rows, len(nvec))
    out = np.zeros((rows * n_blocks, period), dtype=np.int64)
    out[active] = picks
    return out.reshape(rows, len(nvec))


def flat_mask_of(mask: Any, nvec: np.ndarray) -> np.ndarray:
    """One agent's mask in the flat layout, from either layout (a tuple is joined; a flat array is checked)."""
    size = int(np.sum(nvec))
    if isinstance(mask, tuple):
        if len(mask) != len(nvec):
            raise ValueError(f"a tuple mask needs one array per component ({len(nvec)}), not {len(mask)}")
        flat = np.concatenate([np.asarray(m).reshape(-1) for m in mask])
    else:
        flat = np.asarray(mask).reshape(-1)
    if flat.shape != (size,):
        raise ValueError(f"mask has {flat.size} entries; expected sum(nvec) = {size}")
    return flat


def sample_action(rng: np.random.Generator, mask: Any, nvec: np.ndarray) -> np.ndarray:
    """One uniformly random action allowed by ``mask``, in the flat or the tuple layout (see the module doc)."""
    nvec = np.asarray(nvec)
    return sample_masked(rng, flat_mask_of(mask, nvec)[None], nvec)[0]


class MaskedMultiDiscrete(spaces.MultiDiscrete):
    """``MultiDiscrete`` whose ``sample(mask=...)`` takes the flat mask layout as well as gymnasium's tuple.

    With a mask it draws as :func:`sample_action` does, from the space's own
    ``np_random`` (so ``space.seed(s)`` makes it reproducible); without one it
    is gymnasium's ``MultiDiscrete.sample``.
    """

    def __init__(self, nvec, dtype=np.int64, seed=None, start=None):
        super().__init__(nvec, dtype=dtype, seed=seed, start=start)
        self.nvec.flags.writeable = False  # (the sampler then knows its layout without hashing nvec each call)

    def sample(self, mask: Any = None, probability: Any = None) -> np.ndarray:
        if mask is None or probability is not None:
            return super().sample(mask=mask, probability=probability)
        return sample_action(self.np_random, mask, self.nvec).astype(self.dtype)

"""Unit-level masks for the global representation: each component masked given the ones before it.

The env's mask of the global representation is factored: ``x`` allows every column
holding an own idle unit, ``y`` every such row, the action type and the direction
the union over all idle units. A sampled combination can then name an empty cell,
the wrong unit, or a command the named unit cannot do. With unit masks the four
components are sampled in order from the same network logits, each masked by what
is legal given the earlier choices:

=====  ==============================================================
 step   allowed values
=====  ==============================================================
 x      columns holding an own idle unit
 y      rows holding an own idle unit in column x
 type   action types the unit at (x, y) can legally be given now
 dir    directions legal for that unit and that type (0 for a wait)
=====  ==============================================================

so every sampled action is a legal command to an idle unit. The masks actually
used are returned in the env's flat layout, so the learner's loss (the log-prob
of the sampled action under these masks, the sum of the four conditional
log-probabilities) and entropy are computed exactly as for ordinary masks.
When the player has no idle unit every component allows only 0 (log-prob 0).
"""

from __future__ import annotations

import numpy as np


def _legal_vectors(rep, gs, player: int) -> list[tuple[int, int, int, int]]:
    pending = gs.pending
    out = []
    for u in gs.units:
        if u.player != player or u.id in pending:
            continue
        for a in gs.legal_actions(u, rep.wait_duration):
            vec = rep.encode(gs, player, u.id, a)
            if vec is not None:
                out.append((int(vec[0]), int(vec[1]), int(vec[2]), int(vec[3])))
    return out


def _pick(logits: np.ndarray, allowed: set[int], rng: np.random.Generator, greedy: bool) -> int:
    idx = np.fromiter(sorted(allowed), dtype=np.int64)
    z = logits[idx]
    if greedy:
        return int(idx[int(np.argmax(z))])
    p = np.exp(z - z.max())
    k = int(np.searchsorted(np.cumsum(p / p.sum()), rng.random(), side="right"))
    return int(idx[min(k, len(idx) - 1)])


def sample(rep, states, players, logits: np.ndarray, rng: np.random.Generator, greedy: bool = False):
    """Actions ``(B, 4)`` and the flat masks ``(B, sum(nvec))`` used, one row per (state, player)."""
    nvec = [int(n) for n in np.asarray(rep.action_nvec).ravel()]
    offsets = np.concatenate([[0], np.cumsum(nvec)[:-1]]).astype(np.int64)
    b = len(states)
    actions = np.zeros((b, 4), dtype=np.int64)
    masks = np.zeros((b, int(sum(nvec))), dtype=bool)
    for r in range(b):
        legal = _legal_vectors(rep, states[r], int(players[r]))
        row = logits[r]
        if not legal:
            masks[r, offsets] = True
            continue
        chosen: list[int] = []
        for i in range(4):
            allowed = {v[i] for v in legal if all(v[j] == chosen[j] for j in range(i))}
            seg = row[offsets[i] : offsets[i] + nvec[i]]
            c = _pick(seg, allowed, rng, greedy)
            chosen.append(c)
            masks[r, offsets[i] + np.fromiter(allowed, dtype=np.int64)] = True
        actions[r] = chosen
    return actions, masks

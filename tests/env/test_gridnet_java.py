"""GridNet observations and masks equal, element for element, those computed by gym-microrts's Java side.

The fixtures (``tests/data/gridnet/``, see its README) were produced by the Java code of gym-microrts
(Farama-Foundation/MicroRTS: the engine gym-microrts 0.6.1 pins, and the code 0.6.0 pins, whose
player-1 view marks resource piles as "self": ``v060_piles=True``) while replaying golden traces; here
the same traces are replayed in our engine and compared at the recorded cycles. The raw planes are
one-hot encoded as gym-microrts's Python side does (clip to 5, 5, 3, 8, 6 values).
"""

from pathlib import Path

import numpy as np
import pytest

from beclone.engine.maps import load_map
from beclone.engine.trace import replay
from beclone.env.gridnet import GridnetRepresentation

DATA = Path(__file__).resolve().parents[1] / "data"
GAMES = {"RR_vs_WR_16x16": "16x16/basesWorkers16x16.xml", "LR_vs_WD_8x8": "8x8/basesWorkers8x8.xml"}
PLANES = np.array([5, 5, 3, 8, 6])
OFFSETS = np.concatenate([[0], np.cumsum(PLANES)])


def one_hot(raw: np.ndarray) -> np.ndarray:
    """gym-microrts's encoding of a ``(5, h, w)`` raw observation into ``(h, w, 27)``."""
    _, h, w = raw.shape
    codes = raw.reshape(5, -1).astype(np.int64).clip(0, PLANES[:, None] - 1) + OFFSETS[:-1, None]
    out = np.zeros((h * w, OFFSETS[-1]), dtype=np.int64)
    for i in range(5):
        out[np.arange(h * w), codes[i]] = 1
    return out.reshape(h, w, -1)


@pytest.mark.parametrize("version", ["0.6.1", "0.6.0"])
@pytest.mark.parametrize("game", sorted(GAMES))
def test_observations_and_masks_equal_the_java_ones(game, version):
    suffix = ".v060" if version == "0.6.0" else ""
    data = np.load(DATA / "gridnet" / f"{game}{suffix}.npz")
    times = [int(t) for t in data["times"]]
    masks = np.unpackbits(data["masks"], axis=-1)[..., :79].astype(np.int64)
    gs = load_map(GAMES[game]).new_game()
    rep = GridnetRepresentation(gs.width, gs.height, v060_piles=version == "0.6.0")
    n = gs.width * gs.height
    checked = []

    def on_state(g):
        if g.time not in times:
            return
        i = times.index(g.time)
        for p in (0, 1):
            ours = np.asarray(rep.observe(g, p)).astype(np.int64)
            np.testing.assert_array_equal(ours, one_hot(data["raw_obs"][i, p]), err_msg=f"t={g.time} player {p}")
            mask = rep.flat_mask(g, p).reshape(n, 78).astype(np.int64)
            np.testing.assert_array_equal(mask, masks[i, p, :, 1:], err_msg=f"mask t={g.time} player {p}")
            idle = np.zeros(n, dtype=np.int64)
            for u in rep.idle_units(g, p):
                idle[u.x + u.y * g.width] = 1
            np.testing.assert_array_equal(idle, masks[i, p, :, 0], err_msg=f"idle units t={g.time} player {p}")
        checked.append(g.time)

    result = replay(DATA / "golden" / f"{game}.jsonl.gz", gs, on_state)
    assert result.identical, result.message
    assert checked == times
    assert masks[..., 0].sum() > 50  # the recorded cycles command real units
    assert masks[..., 30:].sum() > 0  # and include attack targets

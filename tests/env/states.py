"""Random game states for the env tests: both players give random legal commands to their idle units."""

from __future__ import annotations

import random

from beclone.engine.game import GameState
from beclone.engine.maps import load_map

MAPS = ("4x4/basesWorkers4x4.xml", "8x8/basesWorkersBarracks8x8.xml", "8x8/melee8x8Mixed6.xml")


def random_states(
    map_name: str, count: int, seed: int = 0, every: int = 7, money: int | None = None
) -> list[GameState]:
    """``count`` snapshots of one random game, taken every ``every`` cycles (restarted when it ends)."""
    rng = random.Random(seed)
    gm = load_map(map_name)
    gs = gm.new_game(seed=seed)
    if money is not None:
        gs.res = [money, money]
    out: list[GameState] = []
    while len(out) < count:
        for p in (0, 1):
            cmds = []
            for u in gs.units:
                if u.player == p and gs.is_idle(u) and rng.random() < 0.7:
                    cmds.append((u.id, rng.choice(gs.legal_actions(u))))
            gs.issue(p, cmds)
        if gs.cycle() or gs.time > 600:
            gs = gm.new_game(seed=rng.randrange(1 << 30))
            if money is not None:
                gs.res = [money, money]
        if gs.time % every == 0:
            out.append(gs.clone())
    return out

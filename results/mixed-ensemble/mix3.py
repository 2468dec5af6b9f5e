"""The ensemble mix3 of make.py as a policy of its own, for specs that take no keyword arguments
(``beclone demos --experts results/mixed-ensemble/mix3.py:Mix3``): it samples its actions."""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "ensemble"))
from ensemble import Ensemble  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
from make import ENSEMBLES  # noqa: E402


class Mix3(Ensemble):
    """seat-s0, si-s0-t and w64-winners-s1, their logits averaged; samples unless ``greedy``."""

    def __init__(self, greedy: bool = False, seed: int | None = None):
        paths, weights = ENSEMBLES["mix3"]
        super().__init__(paths, greedy=greedy, seed=seed, weights=weights)

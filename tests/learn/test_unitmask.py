import numpy as np

from beclone.engine.maps import load_map
from beclone.env.global_repr import GlobalRepresentation
from beclone.learn import unitmask
from beclone.learn.a2c import A2CConfig, A2CTrainer


def test_every_sampled_action_is_a_legal_command_to_an_idle_unit():
    gs = load_map("8x8/baseTwoWorkersMaxResources8x8.xml").new_game()
    rep = GlobalRepresentation(8, 8)
    rng = np.random.default_rng(0)
    for _ in range(300):
        logits = rng.normal(size=(1, int(rep.action_nvec.sum()))) * 3
        acts, masks = unitmask.sample(rep, [gs], [0], logits, rng)
        cmds = rep.decode(gs, 0, acts[0])
        idle = [u for u in gs.units if u.player == 0 and gs.is_idle(u)]
        if idle:
            assert len(cmds) == 1
            u = gs.unit(cmds[0][0])
            assert gs.is_idle(u) and gs.is_legal(u, cmds[0][1])
            # the chosen values are allowed by the returned masks, component by component
            offsets = np.concatenate([[0], np.cumsum(rep.action_nvec)[:-1]])
            assert masks[0, offsets + acts[0]].all()
        else:
            assert masks[0].sum() == 4 and (acts[0] == 0).all()
        gs.issue(0, cmds)
        gs.cycle()


def test_greedy_follows_the_logits_within_the_mask():
    gs = load_map("4x4/baseTwoWorkersMaxResources4x4.xml").new_game()
    rep = GlobalRepresentation(4, 4)
    logits = np.zeros((1, 16))
    logits[0, 0] = 5.0  # prefers column 0: the worker at (0, 1)
    logits[0, 8 + 2] = 5.0  # prefers harvest
    acts, _ = unitmask.sample(rep, [gs], [0], logits, np.random.default_rng(0), greedy=True)
    assert acts[0].tolist()[:3] == [0, 1, 2]


def test_trainer_with_unit_masks_runs():
    tr = A2CTrainer(A2CConfig(unit_masks=True, num_envs=2, hidden=(16,), max_cycles=100))
    stats = tr.train(40)
    assert tr.global_step >= 40 and np.isfinite(stats["pg_loss"])

import types

import numpy as np
import pytest
from gymnasium.utils.env_checker import data_equivalence
from pettingzoo.test import api_test, max_cycles_test, parallel_api_test, render_test, seed_test
from pettingzoo.utils.conversions import parallel_to_aec

import beclone.env as benv
from beclone.env import rewards as R

MAP4 = "4x4/basesWorkers4x4.xml"
REPS = ["global", "gridnet"]
LAYOUTS = ["flat", "tuple"]


def _make(rep, **kw):
    kw.setdefault("map", MAP4)
    kw.setdefault("max_cycles", 300)
    return benv.parallel_env(representation=rep, **kw)


@pytest.mark.parametrize("layout", LAYOUTS)
@pytest.mark.parametrize("rep", REPS)
def test_parallel_api(rep, layout):
    parallel_api_test(_make(rep, mask_layout=layout), num_cycles=300)


def test_parallel_api_against_a_bot():
    parallel_api_test(_make("gridnet", opponent="WorkerRush", map="8x8/basesWorkers8x8.xml"), num_cycles=300)


@pytest.mark.parametrize("layout", LAYOUTS)
@pytest.mark.parametrize("rep", REPS)
def test_aec_api(rep, layout):
    api_test(parallel_to_aec(_make(rep, mask_layout=layout)), num_cycles=200)


@pytest.mark.parametrize("layout", LAYOUTS)
@pytest.mark.parametrize("rep", REPS)
def test_seed(rep, layout):
    seed_test(lambda: parallel_to_aec(_make(rep, mask_layout=layout)), num_cycles=200)


@pytest.mark.parametrize("layout", LAYOUTS)
@pytest.mark.parametrize("rep", REPS)
def test_render(rep, layout):
    render_test(lambda render_mode=None: parallel_to_aec(_make(rep, render_mode=render_mode, mask_layout=layout)))


@pytest.mark.parametrize("layout", LAYOUTS)
@pytest.mark.parametrize("rep", REPS)
def test_max_cycles(rep, layout):
    mod = types.SimpleNamespace(
        parallel_env=lambda max_cycles: _make(rep, max_cycles=max_cycles, mask_layout=layout),
        env=lambda max_cycles: parallel_to_aec(_make(rep, max_cycles=max_cycles, mask_layout=layout)),
    )
    max_cycles_test(mod)


def _episode(env, seed):
    obs, infos = env.reset(seed=seed)
    for a in env.possible_agents:
        env.action_space(a).seed(seed + 1)
    out = [obs]
    while env.agents:
        acts = {a: env.action_space(a).sample(mask=obs[a]["action_mask"]) for a in env.agents}
        obs, rew, term, trunc, infos = env.step(acts)
        out.append((obs, rew, term, trunc, infos))
    return out


@pytest.mark.parametrize("layout", LAYOUTS)
@pytest.mark.parametrize("rep", REPS)
def test_whole_episodes_are_deterministic(rep, layout):
    a = _episode(_make(rep, max_cycles=120, mask_layout=layout), 11)
    b = _episode(_make(rep, max_cycles=120, mask_layout=layout), 11)
    assert len(a) == len(b) == 121
    assert data_equivalence(a, b)
    c = _episode(_make(rep, max_cycles=120, mask_layout=layout), 12)
    assert not data_equivalence(a, c)


def test_agents_removed_at_truncation_and_info_contents():
    env = _make("global", max_cycles=3)
    obs, infos = env.reset(seed=0)
    assert env.agents == ["player_0", "player_1"]
    mask = obs["player_0"]["action_mask"]
    assert isinstance(mask, np.ndarray) and mask.dtype == np.int8 and mask.shape == (16,)
    for _ in range(3):
        obs, rew, term, trunc, infos = env.step({})
        assert all(isinstance(v, bool) for v in term.values())
    assert trunc == {"player_0": True, "player_1": True} and not any(term.values())
    assert env.agents == []
    assert infos["player_0"]["reward_components"].shape == (R.N_COMPONENTS,)
    assert infos["player_0"]["cycle"] == 3


def test_invalid_actions_never_raise_and_are_counted():
    env = _make("gridnet")
    env.reset(seed=0)
    bad = np.full(env.action_space("player_0").shape, 3)  # every cell: return, direction 3: illegal
    obs, rew, term, trunc, infos = env.step({"player_0": bad, "player_1": "not an action"})
    assert infos["player_0"]["invalid"] >= 1
    assert infos["player_1"]["invalid"] == 1


def test_opponent_seat_and_termination():
    env = _make("global", opponent="Idle", max_cycles=100)
    obs, infos = env.reset(seed=0)
    assert env.possible_agents == ["player_0"] and list(obs) == ["player_0"]
    env2 = benv.parallel_env(map=MAP4, opponent="Idle", opponent_seat=0)
    assert env2.possible_agents == ["player_1"]


def test_termination_at_game_over_with_win_reward():
    env = _make("global", reward_weights={"win_loss": 10.0})
    env.reset(seed=0)
    gs = env.gs
    for u in [u for u in gs.units if u.player == 1]:
        gs.remove_unit(u)
    obs, rew, term, trunc, infos = env.step({})
    assert term == {"player_0": True, "player_1": True}
    assert rew == {"player_0": 10.0, "player_1": -10.0}
    assert env.agents == []


def test_state_and_render():
    env = _make("global", render_mode="ansi")
    env.reset(seed=0)
    s = env.state()
    assert s.shape == (4, 4, 27) and env.state_space.contains(s)
    text = env.render()
    from beclone.engine.render import ansi_frame

    assert text == ansi_frame(env.gs, color=False)
    assert text.startswith("t=0") and "W" in text and "$" in text
    img = _make("gridnet", render_mode="rgb_array")
    img.reset(seed=0)
    pic = img.render()
    assert pic.shape == (4 * 32, 4 * 32, 3) and pic.dtype == np.uint8


def test_registered_with_pettingzoo():
    import pettingzoo

    env = pettingzoo.make("parallel", benv.ENV_ID, map=MAP4, representation="gridnet")
    obs, _ = env.reset(seed=0)
    assert obs["player_0"]["observation"].shape == (4, 4, 27)
    assert obs["player_0"]["action_mask"].shape == (4 * 4 * 78,)


def test_spaces_are_cached():
    env = _make("gridnet")
    assert env.observation_space("player_0") is env.observation_space("player_0")
    assert env.action_space("player_1") is env.action_space("player_1")

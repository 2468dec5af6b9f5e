import numpy as np
import pytest

from beclone.engine.actions import NONE, UnitAction
from beclone.env import rewards as R
from beclone.env.sampling import sample_masked
from beclone.env.vector import VecEnv

MAP4 = "4x4/baseTwoWorkersMaxResources4x4.xml"
MAP8 = "8x8/basesWorkers8x8.xml"


def _run(venv, steps, seed):
    rng = np.random.default_rng(seed)
    obs, masks = venv.reset(seed=seed)
    trace = [obs.copy()]
    episodes = []
    rew = []
    for _ in range(steps):
        a = sample_masked(rng, masks, venv.action_nvec)
        obs, masks, r, d, info = venv.step(a)
        trace.append(obs.copy())
        rew.append(r.copy())
        episodes += info["episodes"]
    return np.array(trace), np.array(rew), episodes


def _flat_index(nvec, a):
    offsets = np.concatenate([[0], np.cumsum(nvec)[:-1]])
    return a + offsets


def test_each_map_of_a_list_may_have_its_own_cycle_limit():
    v = VecEnv([MAP4, "4x4/basesWorkers4x4.xml"], num_envs=3, opponent="Idle", max_cycles=50, map_cycles=[10, 25])
    v.reset(seed=0)
    noop = np.zeros((3, 4), dtype=np.int64)
    lengths: dict[int, list[int]] = {}
    for _ in range(50):
        for ep in v.step(noop)[4]["episodes"]:
            lengths.setdefault(ep["env"], []).append(ep["length"])
    # envs 0 and 2 play the first map (10 cycles), env 1 the second (25)
    assert lengths == {0: [10] * 5, 1: [25, 25], 2: [10] * 5}
    with pytest.raises(ValueError, match="one cycle limit of at least 1 per map"):
        VecEnv([MAP4, "4x4/basesWorkers4x4.xml"], num_envs=2, map_cycles=[10])
    with pytest.raises(ValueError, match="one cycle limit of at least 1 per map"):
        VecEnv(MAP4, num_envs=2, map_cycles=[0])


@pytest.mark.parametrize("rep", ["global", "gridnet"])
def test_shapes_and_seat_bookkeeping(rep):
    v = VecEnv(MAP8, num_envs=3, representation=rep, opponent=None, max_cycles=50)
    assert v.num_rows == 6
    assert v.seats.tolist() == [0, 1, 0, 1, 0, 1]
    assert v.env_index.tolist() == [0, 0, 1, 1, 2, 2]
    obs, masks = v.reset(seed=0)
    assert obs.shape == (6, *v.observation_shape) and obs.dtype == np.float32
    assert masks.shape == (6, int(v.action_nvec.sum())) and masks.dtype == bool
    b = VecEnv(MAP8, num_envs=3, representation=rep, opponent="Idle", learner_seat=1)
    assert b.num_rows == 3 and b.seats.tolist() == [1, 1, 1] and b.env_index.tolist() == [0, 1, 2]
    # each row's observation is its seat's own view
    gs = v.game_states()[0]
    for row in (0, 1):
        expect = v.representation.observe(gs, int(v.seats[row]))
        assert np.array_equal(obs[row], expect)
        assert np.array_equal(masks[row], v.representation.flat_mask(gs, int(v.seats[row])))


@pytest.mark.parametrize("rep", ["global", "gridnet"])
def test_masked_actions_are_legal_for_gridnet_and_sampled_actions_within_mask(rep):
    v = VecEnv(MAP8, num_envs=2, representation=rep, opponent=None, max_cycles=200)
    rng = np.random.default_rng(1)
    obs, masks = v.reset(seed=1)
    illegal = 0
    for _ in range(120):
        a = sample_masked(rng, masks, v.action_nvec)
        allowed = masks[np.arange(len(a))[:, None], _flat_index(v.action_nvec, a)]
        if rep == "global":
            assert allowed.all()
        before = [g.stats[p].illegal for g in v.game_states() for p in (0, 1)]
        obs, masks, r, d, info = v.step(a)
        after = [g.stats[p].illegal for g in v.game_states() for p in (0, 1)]
        if not d.any():
            illegal += sum(after) - sum(before)
    if rep == "gridnet":
        assert illegal == 0  # per-cell masks are exact: a masked GridNet action is never illegal


@pytest.mark.parametrize("rep", ["global", "gridnet"])
def test_whole_episodes_are_deterministic(rep):
    a = _run(VecEnv(MAP8, num_envs=2, representation=rep, opponent=None, max_cycles=60), 150, seed=7)
    b = _run(VecEnv(MAP8, num_envs=2, representation=rep, opponent=None, max_cycles=60), 150, seed=7)
    assert np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1])
    assert a[2] == b[2] and len(a[2]) == 2 * 2 * 2  # 2 games x 2 seats x 2 episodes of 60 cycles
    c = _run(VecEnv(MAP8, num_envs=2, representation=rep, opponent=None, max_cycles=60), 150, seed=8)
    assert not np.array_equal(a[0], c[0])


def test_auto_reset_and_episode_records():
    v = VecEnv(MAP4, num_envs=2, representation="global", opponent="Idle", max_cycles=30)
    obs, masks = v.reset(seed=0)
    first = obs.copy()
    noop = np.zeros((2, 4), dtype=np.int64)
    for t in range(30):
        obs, masks, r, d, info = v.step(noop)
        assert d.all() == (t == 29)
    assert info["truncated"].all()
    assert len(info["episodes"]) == 2
    ep = info["episodes"][0]
    assert ep["row"] == 0 and ep["env"] == 0 and ep["seat"] == 0 and ep["length"] == 30 and ep["winner"] == -1
    assert set(ep["reward_components"]) == set(R.REWARD_NAMES)
    assert ep["first_harvest_cycle"] == -1 and ep["harvested"] == 0
    assert np.array_equal(obs, first)  # the new game's first observation
    assert v.game_states()[0].time == 0


def test_harvest_rewards_and_first_cycles():
    v = VecEnv(MAP4, num_envs=1, representation="global", opponent="Idle", max_cycles=100)
    v.reset(seed=0)
    harvest_left = np.array([[1, 0, 2, 3]])  # worker at (1,0): harvest the pile on its left
    noop = np.array([[0, 0, 0, 0]])  # (0, 0) holds the resource pile: no command
    obs, masks, r, d, info = v.step(harvest_left)
    assert info["reward_components"][0, R.REWARD_NAMES.index("resource_gather")] == 1
    assert r[0] == 0  # default weights pay at completion
    total = 0.0
    for _ in range(40):
        obs, masks, r, d, info = v.step(noop)
        total += r[0]
    assert total == 1.0
    gs = v.game_states()[0]
    assert gs.unit(7).resources == 1


def test_weights_and_invalid_counts():
    v = VecEnv(MAP4, num_envs=1, opponent="Idle", reward_weights={"resource_gather": 2.0})
    v.reset(seed=0)
    _, _, r, _, info = v.step(np.array([[1, 0, 2, 3]]))
    assert r[0] == 2.0
    _, _, r, _, info = v.step(np.array([[3, 3, 1, 0]]))  # an enemy base: not ours
    assert info["invalid"][0] == 1
    v2 = VecEnv(MAP4, num_envs=1, opponent="Idle")
    v2.reset(seed=0)
    _, _, _, _, info = v2.step(np.array([[0, 1, 1, 0]]))  # worker at (0,1) moves up into the pile: illegal
    assert info["invalid"][0] == 1
    assert v2.game_states()[0].pending[9].action == UnitAction(NONE, 10)


def test_set_opponent_takes_effect_at_next_reset():
    v = VecEnv(MAP4, num_envs=2, representation="global", opponent=None, max_cycles=5)
    v.reset(seed=0)
    assert v.learning.tolist() == [True, True, True, True]
    v.set_opponent(1, "Idle")
    assert v.learning.tolist() == [True, True, True, True]
    noop = np.zeros((4, 4), dtype=np.int64)
    for _ in range(5):
        _, _, _, d, info = v.step(noop)
    assert d.all()
    assert info["learning"].tolist() == [True, True, True, False]
    assert [e["learner"] for e in info["episodes"]] == [True, True, True, True]
    b = VecEnv(MAP4, num_envs=1, opponent="Idle")
    with pytest.raises(ValueError, match="self-play"):
        b.set_opponent(0, None)


def test_bad_arguments():
    with pytest.raises(ValueError, match="same size"):
        VecEnv([MAP4, MAP8], num_envs=2)
    with pytest.raises(ValueError, match="num_envs"):
        VecEnv(MAP4, num_envs=0)
    v = VecEnv(MAP4, num_envs=2)
    with pytest.raises(RuntimeError):
        v.step(np.zeros((2, 4), dtype=np.int64))
    v.reset()
    with pytest.raises(ValueError, match="shape"):
        v.step(np.zeros((3, 4), dtype=np.int64))


def test_map_list_cycles_over_games():
    v = VecEnv([MAP8, "8x8/basesWorkers8x8A.xml"], num_envs=3, opponent="Idle")
    v.reset(seed=0)
    names = [g.name for g in v.game_states()]
    assert names[0] == names[2] != names[1]


@pytest.mark.parametrize("rep", ["global", "gridnet"])
def test_rotated_partial_rows_of_a_symmetric_map(rep):
    opts = {"rotate": True, "full_actions": True} if rep == "global" else {"rotate": True}
    v = VecEnv(
        "16x16/basesWorkers16x16.xml", num_envs=1, representation=rep, repr_options=opts, opponent=None, partial=True
    )
    obs, masks = v.reset(seed=0)
    gs = v.game_states()[0]
    assert v.representation.partial and v.representation.rotate
    for row in (0, 1):
        assert np.array_equal(obs[row], v.representation.observe(gs, row))
    # the map is symmetric under a half turn: both seats see the same start, and may do the same things
    assert np.array_equal(obs[0], obs[1])
    assert np.array_equal(masks[0], masks[1])
    # the same action vector from both seats gives mirrored commands
    rng = np.random.default_rng(0)
    a = sample_masked(rng, masks[:1], v.action_nvec)
    c0 = v.representation.decode(gs, 0, a[0])
    c1 = v.representation.decode(gs, 1, a[0])
    assert len(c0) == len(c1) >= 1
    for (u0, a0), (u1, a1) in zip(sorted(c0), sorted(c1)):
        assert (gs.unit(u0).x, gs.unit(u0).y) == (15 - gs.unit(u1).x, 15 - gs.unit(u1).y)
        assert a0.type == a1.type
        if a0.type in (1, 2, 3, 4):
            assert a1.parameter == (a0.parameter + 2) % 4


@pytest.mark.parametrize("rep", ["global", "gridnet"])
@pytest.mark.parametrize("opponent", [None, "WorkerRush"])
def test_rows_always_equal_fresh_observations_and_masks(rep, opponent):
    # rows of games where nothing happened are kept from the last step: they must still be exact
    v = VecEnv(MAP8, num_envs=2, representation=rep, opponent=opponent, max_cycles=150)
    rng = np.random.default_rng(5)
    obs, masks = v.reset(seed=5)
    for _ in range(400):
        obs, masks, r, d, info = v.step(sample_masked(rng, masks, v.action_nvec))
        for row in range(v.num_rows):
            gs = v.game_states()[int(v.env_index[row])]
            seat = int(v.seats[row])
            assert np.array_equal(obs[row], v.representation.observe(gs, seat))
            assert np.array_equal(masks[row], v.representation.flat_mask(gs, seat))

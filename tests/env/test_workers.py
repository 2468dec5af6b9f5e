import gc
import os
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

from beclone.env.global_repr import GlobalRepresentation
from beclone.env.sampling import sample_masked
from beclone.env.vector import VecEnv
from beclone.env.workers import WorkerError, WorkerVecEnv, make_vec_env
from beclone.policy import PolicyError, make_policy

MAP8 = "8x8/basesWorkers8x8.xml"
MAPS8 = [MAP8, "8x8/TwoBasesWorkers8x8.xml"]
INFO_ARRAYS = ("reward_components", "invalid", "truncated", "learning")


def _same_step(a, b):
    for x, y in zip(a[:4], b[:4]):
        assert x.dtype == y.dtype and np.array_equal(x, y)
    assert list(a[4]) == list(b[4])
    for k in INFO_ARRAYS:
        assert a[4][k].dtype == b[4][k].dtype and np.array_equal(a[4][k], b[4][k]), k
    assert a[4]["episodes"] == b[4]["episodes"]


def _lockstep(one, many, steps, seed, rng_seed, between=None):
    """Step both runners with the same random masked actions; returns the episodes they reported."""
    rng = np.random.default_rng(rng_seed)
    o1, m1 = one.reset(seed=seed)
    o2, m2 = many.reset(seed=seed)
    assert np.array_equal(o1, o2) and np.array_equal(m1, m2)
    assert np.array_equal(one.learning, many.learning)
    episodes = []
    for t in range(steps):
        if between is not None:
            between(t)
        a = sample_masked(rng, m1, one.action_nvec)
        s1 = one.step(a)
        s2 = many.step(a)
        _same_step(s1, s2)
        episodes += s1[4]["episodes"]
        m1 = s1[1]
    return episodes


@pytest.mark.parametrize(
    "rep, opponent, seat, workers, in_process",
    [
        ("gridnet", None, 0, 2, True),
        ("global", None, 0, 3, False),
        ("gridnet", "WorkerRush", 1, 2, False),
        ("global", "object", 0, 3, True),
    ],
)
def test_same_games_as_one_process(rep, opponent, seat, workers, in_process):
    if opponent == "object":
        opponent = make_policy("WorkerRush")  # a policy object reaches the workers pickled
    kw = dict(map=MAPS8, num_envs=5, representation=rep, opponent=opponent, max_cycles=40, learner_seat=seat)
    one = VecEnv(**kw)
    with WorkerVecEnv(**kw, workers=workers, in_process=in_process) as many:
        assert len(many._procs) == workers - in_process
        assert many.num_rows == one.num_rows and many.num_envs == 5
        assert np.array_equal(many.seats, one.seats) and np.array_equal(many.env_index, one.env_index)
        assert many.observation_shape == one.observation_shape
        assert np.array_equal(many.action_nvec, one.action_nvec)
        assert np.array_equal(many.learning, one.learning)

        def between(t):
            if t == 30:  # a bot takes over game 3 (the last worker's) at its next reset
                for v in (one, many):
                    v.set_opponent(3, "Passive")
            if t == 60:
                for v in (one, many):  # weights changed in place reach the workers
                    v.weights[:] = np.arange(1, len(v.weights) + 1, dtype=v.weights.dtype)

        episodes = _lockstep(one, many, 100, seed=11, rng_seed=3, between=between)
        assert len(episodes) >= 2 * one.num_rows  # every row through at least two episodes
        assert len({ep["map"] for ep in episodes}) == 2  # the list of maps, cycled by global game index
        assert {ep["env"] for ep in episodes} == set(range(5))
        assert any(ep["env"] == 3 and not ep["learner"] for ep in episodes) == (opponent is None)
        # a reset with another seed, and another with none (the last seed kept)
        _lockstep(one, many, 45, seed=99, rng_seed=4)
        _lockstep(one, many, 5, seed=None, rng_seed=5)
        # copies of the games, equal to the single runner's
        for g1, g2 in zip(one.game_states(), many.game_states()):
            for player in (0, 1):
                assert np.array_equal(one.representation.observe(g1, player), many.representation.observe(g2, player))
    one.close()


def test_episode_records_number_rows_and_envs_globally():
    kw = dict(map=MAP8, num_envs=4, representation="global", opponent=None, max_cycles=10)
    one = VecEnv(**kw)
    with make_vec_env(**kw, workers=2, start_method="spawn") as many:
        episodes = _lockstep(one, many, 10, seed=0, rng_seed=0)
    assert sorted((ep["row"], ep["env"]) for ep in episodes) == [(r, r // 2) for r in range(8)]
    assert [ep["seed"] for ep in episodes if ep["seat"] == 0] == [0, 1, 2, 3]  # seed + i, as one runner


def test_one_worker_is_a_plain_vec_env_and_bad_worker_counts_name_the_field():
    v = make_vec_env(MAP8, num_envs=2, workers=1)
    assert type(v) is VecEnv
    v.close()
    for bad in (0, 3, -1, True, 1.5, "2"):
        with pytest.raises(ValueError, match="workers"):
            make_vec_env(MAP8, num_envs=2, workers=bad)
    with pytest.raises(ValueError, match="workers"):
        WorkerVecEnv(MAP8, num_envs=2, workers=3)
    with pytest.raises(ValueError, match="start_method"):
        WorkerVecEnv(MAP8, num_envs=2, workers=2, start_method="thread")
    with pytest.raises(ValueError, match="num_envs"):  # VecEnv's own checks come first
        WorkerVecEnv(MAP8, num_envs=0, workers=1)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    return True


def test_close_ends_every_worker_and_the_runner():
    v = WorkerVecEnv(MAP8, num_envs=3, opponent=None, workers=3, start_method="fork")
    pids = [p.pid for p in v._procs]
    assert len(pids) == 2 and all(_alive(p) for p in pids)  # the third slice is stepped in this process
    v.reset(seed=0)
    v.close()
    assert not any(_alive(p) for p in pids)
    v.close()  # twice is fine
    with pytest.raises(RuntimeError, match="closed"):
        v.reset(seed=0)
    with pytest.raises(RuntimeError, match="closed"):
        v.step(np.zeros((v.num_rows, len(v.action_nvec)), dtype=np.int64))


def test_garbage_collection_ends_the_workers():
    v = WorkerVecEnv(MAP8, num_envs=2, workers=2, start_method="fork")
    pids = [p.pid for p in v._procs]
    del v
    gc.collect()
    assert not any(_alive(p) for p in pids)


def test_a_dead_worker_is_one_clear_error_not_a_hang():
    v = WorkerVecEnv(MAP8, num_envs=4, opponent=None, workers=3, start_method="fork")
    obs, masks = v.reset(seed=0)
    pids = [p.pid for p in v._procs]
    os.kill(pids[0], signal.SIGKILL)
    rng = np.random.default_rng(0)
    with pytest.raises(WorkerError, match=r"worker 0 \(games 0\.\.1.*died during step"):
        v.step(sample_masked(rng, masks, v.action_nvec))
    assert not _alive(pids[1])  # the other worker was closed with it
    with pytest.raises(RuntimeError, match="closed"):
        v.reset(seed=0)


class ExplodingRepresentation(GlobalRepresentation):
    """Global, but decoding raises once the game reaches cycle 5."""

    def decode_prepared(self, gs, player, prepared, seat):
        if gs.time >= 5:
            raise ArithmeticError("decoder failed at cycle 5")
        return super().decode_prepared(gs, player, prepared, seat)


def test_a_worker_that_raises_is_one_clear_error_with_its_traceback():
    v = WorkerVecEnv(MAP8, num_envs=2, representation=ExplodingRepresentation, opponent=None, workers=2)
    obs, masks = v.reset(seed=0)
    rng = np.random.default_rng(0)
    with pytest.raises(WorkerError, match="worker 0 .*failed during step: ArithmeticError: decoder failed") as err:
        for _ in range(10):
            obs, masks, *_ = v.step(sample_masked(rng, masks, v.action_nvec))
    assert "decode_prepared" in str(err.value.__cause__)  # the worker's traceback
    with pytest.raises(RuntimeError, match="closed"):
        v.step(sample_masked(rng, masks, v.action_nvec))


class _LockedBot:
    """A policy holding a lock: it cannot be pickled."""

    def __init__(self):
        self.lock = threading.Lock()

    def reset(self, player, view):
        pass

    def act(self, view):
        return []


def test_opponents_reach_the_workers_or_are_refused_clearly():
    with pytest.raises(TypeError, match="opponent .*cannot be pickled"):
        WorkerVecEnv(MAP8, num_envs=2, opponent=_LockedBot(), workers=2)
    # a bad spec is raised as the worker raised it, and nothing is left running
    with pytest.raises(PolicyError):
        WorkerVecEnv(MAP8, num_envs=2, opponent="NoSuchBot", workers=2, start_method="fork")
    with WorkerVecEnv(MAP8, num_envs=2, opponent=None, workers=2, start_method="fork") as v:
        with pytest.raises(TypeError, match="opponent .*cannot be pickled"):
            v.set_opponent(1, _LockedBot())
        with pytest.raises(PolicyError):
            v.set_opponent(1, "NoSuchBot")  # the runner stays usable
        with pytest.raises(IndexError):
            v.set_opponent(2, "Idle")
        v.set_opponent(1, "Idle")
        v.reset(seed=0)
        assert v.learning.tolist() == [True, True, True, False]
    with WorkerVecEnv(MAP8, num_envs=2, opponent="Idle", workers=2, start_method="fork") as v:
        with pytest.raises(ValueError, match="self-play"):
            v.set_opponent(0, None)


def test_step_checks_actions():
    with WorkerVecEnv(MAP8, num_envs=2, workers=2, start_method="fork") as v:
        with pytest.raises(RuntimeError, match="before reset"):
            v.step(np.zeros((v.num_rows, len(v.action_nvec)), dtype=np.int64))
        v.reset(seed=0)
        with pytest.raises(ValueError, match="shape"):
            v.step(np.zeros((v.num_rows + 1, len(v.action_nvec)), dtype=np.int64))
        with pytest.raises(TypeError, match="integers"):
            v.step(np.zeros((v.num_rows, len(v.action_nvec)), dtype=np.float32))


def test_the_workers_module_imports_no_torch():
    code = "import sys, beclone.env.workers; assert 'torch' not in sys.modules, 'torch imported'"
    subprocess.run([sys.executable, "-c", code], check=True)


class InterruptedRepresentation(GlobalRepresentation):
    """Global, but Ctrl-C strikes while the game at cycle 5 is decoded."""

    def decode_prepared(self, gs, player, prepared, seat):
        if gs.time >= 5:
            raise KeyboardInterrupt
        return super().decode_prepared(gs, player, prepared, seat)


def test_an_interrupted_step_closes_the_runner():
    # one slice, stepped in this process: requests and replies would no longer pair up after it
    v = WorkerVecEnv(MAP8, num_envs=2, representation=InterruptedRepresentation, opponent=None, workers=1)
    assert v._procs == []
    obs, masks = v.reset(seed=0)
    rng = np.random.default_rng(0)
    with pytest.raises(KeyboardInterrupt):
        for _ in range(10):
            obs, masks, *_ = v.step(sample_masked(rng, masks, v.action_nvec))
    with pytest.raises(RuntimeError, match="closed"):
        v.reset(seed=0)


def test_workers_end_when_the_main_process_is_killed(tmp_path):
    script = tmp_path / "main.py"
    script.write_text(
        "import sys, time\n"
        "from beclone.env.workers import WorkerVecEnv\n"
        "if __name__ == '__main__':\n"
        f"    v = WorkerVecEnv({MAP8!r}, num_envs=2, workers=2, in_process=False)\n"
        "    v.reset(seed=0)\n"
        "    print(' '.join(str(p.pid) for p in v._procs), flush=True)\n"
        "    time.sleep(60)\n"
    )
    main = subprocess.Popen([sys.executable, str(script)], stdout=subprocess.PIPE, text=True)
    try:
        pids = [int(p) for p in main.stdout.readline().split()]
        assert len(pids) == 2 and all(_alive(p) for p in pids)
    finally:
        main.kill()
        main.wait()
    deadline = time.monotonic() + 10
    while any(_alive(p) for p in pids) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not any(_alive(p) for p in pids)  # each saw its pipe end and left


def test_each_map_keeps_its_own_cycle_limit_across_workers():
    kw = dict(map=MAPS8, num_envs=3, representation="global", opponent="Idle", max_cycles=40, map_cycles=[12, 30])
    one = VecEnv(**kw)
    with make_vec_env(**kw, workers=2, start_method="spawn") as many:
        episodes = _lockstep(one, many, 40, seed=0, rng_seed=1)
    # games 0 and 2 play the first map (12 cycles at most), game 1 the second (30)
    assert {ep["env"] for ep in episodes} == {0, 1, 2}
    for ep in episodes:
        assert ep["length"] <= (30 if ep["env"] == 1 else 12)
    assert any(ep["env"] == 1 and ep["length"] > 12 for ep in episodes)


# what a VecEnv has that a WorkerVecEnv cannot: its live games (they are in the workers; game_states() copies them)
NOT_EXPOSED = {"games"}


def test_every_public_attribute_of_a_vec_env_is_exposed_and_equal():
    kw = dict(map=MAPS8, num_envs=3, representation="gridnet", opponent=None, max_cycles=50, map_cycles=[40, 60])
    one = VecEnv(**kw)
    with WorkerVecEnv(**kw, workers=2, start_method="fork") as many:
        public = {n for n in dir(one) if not n.startswith("_")}
        missing = sorted(public - NOT_EXPOSED - set(dir(many)))
        assert not missing, f"WorkerVecEnv does not expose VecEnv's {missing}"
        for name, value in vars(one).items():
            if name.startswith("_") or name in NOT_EXPOSED:
                continue
            theirs = getattr(many, name)
            if isinstance(value, np.ndarray):
                assert value.dtype == theirs.dtype and np.array_equal(value, theirs), name
            elif name == "maps":
                assert [m.name for m in value] == [m.name for m in theirs]
            elif name == "representation":
                assert type(value) is type(theirs)
            else:
                assert value == theirs, name
    one.close()


def test_a_worker_vec_env_takes_every_vec_env_argument_but_first_env():
    import inspect

    vec = [p for p in inspect.signature(VecEnv).parameters.values() if p.name != "first_env"]
    worker = list(inspect.signature(WorkerVecEnv).parameters.values())
    assert worker[: len(vec)] == vec
    assert [p.name for p in worker[len(vec) :]] == ["workers", "start_method", "in_process"]
    with pytest.raises(TypeError, match="first_env"):
        WorkerVecEnv(MAP8, num_envs=2, first_env=1, workers=2, start_method="fork")
    with pytest.raises(TypeError, match="WorkerVecEnv: .*num_envz"):
        WorkerVecEnv(MAP8, num_envz=2, workers=2, start_method="fork")

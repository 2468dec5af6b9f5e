import copy
import csv

import pytest
import torch

from beclone.config import ConfigError
from beclone.learn.a2c import A2CConfig, A2CTrainer, evaluate_model, reward_weights, run
from beclone.learn.checkpoint import read_checkpoint
from beclone.learn.model import build_network

TINY = dict(
    num_envs=2, n_steps=5, hidden=(32, 32), eval_episodes=2, log_every=200, checkpoint_every=400, max_cycles=300
)


def test_run_writes_folder_and_resumes(tmp_path, monkeypatch):
    from beclone.learn import a2c
    from beclone.learn.common import MetricsLog, RunFolderError

    out = tmp_path / "run"
    r = run(A2CConfig(out=str(out), steps=400, **TINY))
    assert r["steps"] == 400 and r["method"] == "ha"
    for name in ("config.json", "run.json", "settings.json", "metrics.csv", "final.pt", "result.json"):
        assert (out / name).is_file(), name
    assert (out / "checkpoints" / "last.pt").is_file()
    rows = list(csv.DictReader(open(out / "metrics.csv")))
    assert [int(r["step"]) for r in rows] == [200, 400] and "losses/entropy" in rows[0]
    assert set(r["eval"]) >= {"t_first_harvest", "harvest_episodes", "t_first_return", "r", "returned"}
    # the same settings again: the finished run is the answer, nothing is retrained
    stamp = (out / "final.pt").stat().st_mtime_ns
    assert run(A2CConfig(out=str(out), steps=400, **TINY)) == r and (out / "final.pt").stat().st_mtime_ns == stamp
    # other settings: refused, naming the setting; nothing changed
    with pytest.raises(RunFolderError, match="steps 400 there, 800 asked"):
        run(A2CConfig(out=str(out), steps=800, **TINY))
    assert (out / "final.pt").stat().st_mtime_ns == stamp
    # an interrupted run of the same settings continues from its last checkpoint
    cont = tmp_path / "cont"
    real_log = MetricsLog.log

    def killed_at_600(self, row, step_key="step"):
        if row.get("step", 0) >= 600:
            raise KeyboardInterrupt
        real_log(self, row, step_key)

    monkeypatch.setattr(a2c.MetricsLog, "log", killed_at_600)
    with pytest.raises(KeyboardInterrupt):
        run(A2CConfig(out=str(cont), steps=800, **TINY))
    monkeypatch.setattr(a2c.MetricsLog, "log", real_log)
    assert read_checkpoint(cont / "checkpoints" / "last.pt")["meta"]["global_step"] == 400
    r2 = run(A2CConfig(out=str(cont), steps=800, **TINY))
    assert r2["resumed"] and r2["steps"] == 800
    assert [int(r["step"]) for r in csv.DictReader(open(cont / "metrics.csv"))] == [200, 400, 600, 800]


def test_bc_weights_are_transferred_unchanged(tmp_path):
    from beclone.env.global_repr import GlobalRepresentation
    from beclone.learn.checkpoint import save_checkpoint

    rep = GlobalRepresentation(4, 4)
    torch.manual_seed(3)
    net = build_network(rep.observation_shape, rep.action_nvec, "mlp", (32, 32))
    path = save_checkpoint(tmp_path / "bc.pt", net, rep.describe())
    tr = A2CTrainer(A2CConfig(init=str(path), **TINY))
    assert tr.cfg.method == "beclone"
    for (k, a), b in zip(net.state_dict().items(), tr.model.state_dict().values()):
        assert torch.equal(a, b), k
    wrong = GlobalRepresentation(6, 6)
    save_checkpoint(
        tmp_path / "bc6.pt", build_network(wrong.observation_shape, wrong.action_nvec, "mlp", (8,)), wrong.describe()
    )
    with pytest.raises(Exception, match="representation"):
        A2CTrainer(A2CConfig(init=str(tmp_path / "bc6.pt"), **TINY))


def _update_batch(tr, advantage_sign: float):
    """A batch of one state and one action, its return far above (or below) the critic's value."""
    venv = tr.venv
    obs, masks = venv.reset(seed=3)
    obs = torch.from_numpy(obs.copy())[:1].unsqueeze(0)
    masks = torch.from_numpy(masks.copy())[:1].unsqueeze(0)
    with torch.no_grad():
        logits = tr.model.logits(obs[0])
        action = tr._dist(logits, masks[0]).mode().unsqueeze(0)
        value = tr.model.value(obs[0])
    returns = value.reshape(1, 1) + advantage_sign * 10.0
    return obs, masks, action, returns, torch.ones((1, 1), dtype=torch.bool)


def _log_prob(tr, obs, masks, action) -> float:
    with torch.no_grad():
        return float(tr._dist(tr.model.logits(obs[0]), masks[0]).log_prob(action[0]))


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_update_moves_towards_rewarded_actions(sign):
    # one state and one action whose return is above the critic's estimate (sign +1) or below
    # it (-1): the policy-gradient step makes that action more (less) likely
    tr = A2CTrainer(A2CConfig(masking=True, seed=5, entropy_coef=0.0, lr=1e-3, **TINY))
    tr.global_step = 100  # past the (empty) critic warm-up
    batch = _update_batch(tr, sign)
    before = _log_prob(tr, *batch[:3])
    for _ in range(5):
        stats = tr._update([batch])
    after = _log_prob(tr, *batch[:3])
    assert set(stats) >= {"pg_loss", "value_loss", "entropy", "grad_norm"}
    assert (after - before) * sign > 0.05, (before, after)


def test_training_steps_collect_and_update():
    tr = A2CTrainer(A2CConfig(masking=True, seed=5, **TINY))
    stats = tr.train(20)
    assert tr.global_step >= 20 and tr.updates >= 2 and stats["grad_norm"] >= 0


def test_masked_a2c_learns_to_harvest_on_4x4():
    cfg = A2CConfig(masking=True, seed=1, num_envs=8, hidden=(64, 64), eval_episodes=4, max_cycles=2000)
    tr = A2CTrainer(cfg)
    tr.train(12_000)
    e = evaluate_model(tr.model, cfg)
    assert e["returned"] > 40 and e["t_first_harvest"] is not None


def test_self_play_and_reward_presets():
    tr = A2CTrainer(A2CConfig(opponent="self", **TINY))
    assert tr.venv.num_rows == 4
    tr.train(10)
    assert reward_weights(A2CConfig(reward="shaped"))["shaping_empty_move"] == 1.0
    with pytest.raises(ConfigError, match="reward"):
        reward_weights(A2CConfig(reward="gold"))
    with pytest.raises(ConfigError, match="reward_weights"):
        reward_weights(A2CConfig(reward_weights={"gold": 1.0}))


def test_value_warmup_keeps_the_policy():
    tr = A2CTrainer(A2CConfig(value_warmup=1000, **TINY))
    pol = [p.detach().clone() for p in tr.model.policy_net.parameters()]
    val = [p.detach().clone() for p in tr.model.value_net.parameters()]
    tr.train(40)
    assert all(torch.equal(a, b) for a, b in zip(pol, tr.model.policy_net.parameters()))
    assert any(not torch.equal(a, b) for a, b in zip(val, tr.model.value_net.parameters()))


@pytest.mark.parametrize("encoder", ["fcn", "conv"])
def test_value_warmup_keeps_the_policy_of_a_shared_trunk(encoder):
    """With the fcn and conv encoders the value shares layers with the policy: warmup trains the value head alone."""
    cfg = A2CConfig(
        value_warmup=1000, representation="gridnet", encoder=encoder, masking=True, **{**TINY, "hidden": (8,)}
    )
    tr = A2CTrainer(cfg)
    head = tr.model.cells.value if encoder == "fcn" else tr.model.value_head
    head_ids = {id(p) for p in head.parameters()}
    rest = [p.detach().clone() for p in tr.model.parameters() if id(p) not in head_ids]
    start = [p.detach().clone() for p in head.parameters()]
    tr.train(40)
    assert all(torch.equal(a, b) for a, b in zip(rest, (p for p in tr.model.parameters() if id(p) not in head_ids)))
    assert any(not torch.equal(a, b) for a, b in zip(start, head.parameters()))
    tr.train(1000)  # past the warmup the policy learns
    assert any(not torch.equal(a, b) for a, b in zip(rest, (p for p in tr.model.parameters() if id(p) not in head_ids)))


def test_value_trunk_false_keeps_the_value_loss_out_of_the_shared_layers():
    from beclone.env.gridnet import GridnetRepresentation

    rep = GridnetRepresentation(4, 4)
    torch.manual_seed(0)
    model = build_network(rep.observation_shape, rep.action_nvec, "fcn", (8,))
    obs = torch.rand((3, *rep.observation_shape))
    for value_trunk, reaches in ((True, True), (False, False)):
        model.zero_grad()
        logits, value = model(obs, value_trunk=value_trunk)
        value.sum().backward()
        trunk = [p.grad for p in model.cells.trunk.parameters()]
        assert all(g is not None and g.abs().sum() > 0 for g in trunk) is reaches
        assert all(p.grad is not None for p in model.cells.value.parameters())
        assert torch.equal(model(obs)[0], logits.detach())  # the same logits either way
    cfg = A2CConfig(
        value_trunk=False, representation="gridnet", encoder="fcn", masking=True, **{**TINY, "hidden": (8,)}
    )
    tr = A2CTrainer(cfg)
    tr.train(20)  # trains: the policy loss still reaches every layer
    assert tr.global_step >= 20


def _kl_to(trainer, ref_path, obs):
    from beclone.learn.checkpoint import load_model
    from beclone.learn.model import MaskedCategorical

    ref, _ = load_model(ref_path)
    with torch.no_grad():
        nvec = trainer.nvec
        return (
            MaskedCategorical(trainer.model.logits(obs), nvec).kl_from(MaskedCategorical(ref.logits(obs), nvec)).mean()
        )


def test_kl_to_the_reference_keeps_a_fine_tuned_policy_near_it(tmp_path):
    from beclone.env.global_repr import GlobalRepresentation
    from beclone.learn.checkpoint import save_checkpoint

    rep = GlobalRepresentation(4, 4)
    torch.manual_seed(0)
    start = save_checkpoint(
        tmp_path / "start.pt", build_network(rep.observation_shape, rep.action_nvec, "mlp", (32, 32)), rep.describe()
    )
    with pytest.raises(ConfigError, match="kl_coef"):
        A2CTrainer(A2CConfig(kl_coef=1.0, **TINY))
    with pytest.raises(ConfigError, match="kl_coef"):
        A2CTrainer(A2CConfig(kl_coef=-1.0, init=str(start), **TINY))
    kls = {}
    for coef in (0.0, 5.0):
        tr = A2CTrainer(A2CConfig(init=str(start), kl_coef=coef, lr=3e-3, entropy_coef=0.0, **TINY))
        stats = tr.train(10)
        if coef:
            assert stats["kl"] == pytest.approx(0.0, abs=1e-6)  # the first update starts at the reference
        tr.train(600)
        kls[coef] = float(_kl_to(tr, start, tr._obs[0]))
    assert kls[5.0] < 0.5 * kls[0.0]


def test_evaluation_counts_distinct_episodes():
    """Greedy play against Idle is one game whatever the seed; sampled play is one per seed."""
    cfg = A2CConfig(**{**TINY, "max_cycles": 150})
    model = A2CTrainer(cfg).model
    assert evaluate_model(model, cfg, episodes=3, greedy=True)["distinct_episodes"] == 1
    assert evaluate_model(model, cfg, episodes=3, greedy=False)["distinct_episodes"] == 3


def test_env_workers_train_the_same_network_as_one_process():
    from beclone.env.vector import VecEnv
    from beclone.env.workers import WorkerVecEnv

    cfg = dict(TINY, num_envs=3, opponent="self", seed=3, max_cycles=20)
    one = A2CTrainer(A2CConfig(**cfg))
    many = A2CTrainer(A2CConfig(**cfg, env_workers=2))
    assert type(one.venv) is VecEnv and type(many.venv) is WorkerVecEnv and many.venv.workers == 2
    for t in (one, many):
        t.train(150)  # 50 cycles: every game through two episodes
    for a, b in zip(one.model.parameters(), many.model.parameters()):
        assert torch.equal(a, b)
    assert len(one.episodes) >= 12 and one.episodes == many.episodes
    many.venv.close()
    one.venv.close()
    with pytest.raises(ConfigError, match="env_workers"):
        A2CTrainer(A2CConfig(**cfg, env_workers=0))


def _boards(num_envs=(2, 2), max_cycles=40):
    from beclone.env.vector import VecEnv
    from beclone.learn.a2c import BoardsVecEnv

    envs = [
        VecEnv(map=m, num_envs=n, representation="gridnet", opponent="Idle", max_cycles=max_cycles, seed=k)
        for k, (m, n) in enumerate(zip(("4x4/basesWorkers4x4.xml", "NoWhereToRun9x8.xml"), num_envs))
    ]
    return BoardsVecEnv(envs, ["4x4", "9x8"])


def test_an_fcn_learner_trains_on_boards_of_several_sizes():
    cfg = A2CConfig(
        representation="gridnet", encoder="fcn", hidden=(8,), masking=True, num_envs=5, n_steps=4, max_cycles=40
    )
    venv = _boards((3, 2))
    assert venv.board_of(0) == (0, 0) and venv.board_of(3) == (1, 0) and venv.board_of(4) == (1, 1)
    with pytest.raises(IndexError):
        venv.board_of(5)
    tr = A2CTrainer(cfg, venv=venv)
    tr.train(5 * 40)
    assert tr.global_step == 200
    # every env finished a game, numbered across the boards, each with its board's name
    boards = {ep["env"]: ep["board"] for ep in tr.episodes}
    assert boards == {0: "4x4", 1: "4x4", 2: "4x4", 3: "9x8", 4: "9x8"}
    # one update is made of the rows of both boards: leaving the 9x8 rows out changes it
    batches = [tr._rollout(0), tr._rollout(1)]
    start = {k: v.clone() for k, v in tr.model.state_dict().items()}
    opt = copy.deepcopy(tr.optimizer.state_dict())
    tr._update(batches[:1])
    first_only = [p.detach().clone() for p in tr.model.parameters()]
    tr.model.load_state_dict(start)
    tr.optimizer.load_state_dict(opt)
    tr._update(batches)
    assert any(not torch.equal(a, b) for a, b in zip(first_only, tr.model.parameters()))
    venv.close()


def test_a_network_of_one_board_size_is_refused_several():
    cfg = A2CConfig(representation="gridnet", encoder="conv", hidden=(8,), num_envs=4)
    venv = _boards()
    with pytest.raises(ConfigError, match="conv network reads one board size, not 4x4, 9x8.*fcn"):
        A2CTrainer(cfg, venv=venv)
    venv.close()

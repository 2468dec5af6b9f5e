import numpy as np
import pytest
import torch

from beclone.learn.model import MASKED_LOGIT, ActorCritic, InverseDynamics, MaskedCategorical, NetConfig, build_network

NVEC = (4, 4, 4, 4)


def test_mlp_and_conv_shapes():
    for encoder in ("mlp", "conv"):
        net = build_network((4, 4, 35), NVEC, encoder, (32, 32))
        logits, value = net(torch.zeros(3, 4, 4, 35))
        assert logits.shape == (3, 16) and value.shape == (3,)
        assert torch.allclose(net.logits(torch.zeros(3, 4, 4, 35)), logits)


def test_fcn_gives_each_cell_the_logits_of_its_neighbourhood():
    from beclone.env.gridnet import GridnetRepresentation

    rep = GridnetRepresentation(8, 8)
    torch.manual_seed(0)
    net = build_network(rep.observation_shape, rep.action_nvec, "fcn", (16,))
    obs = torch.zeros(2, 8, 8, rep.observation_shape[2])
    logits, value = net(obs)
    assert logits.shape == (2, 64 * 78) and value.shape == (2,)
    assert torch.allclose(net.logits(obs), logits) and torch.allclose(net.value(obs), value)
    # one unit on an empty board, then the same unit one cell to the right: with the board's
    # pooled features unchanged (a lone unit anywhere in the interior), the logits move with it
    a, b = obs.clone(), obs.clone()
    a[0, 4, 3, 5] = 1.0
    b[0, 4, 4, 5] = 1.0
    la, lb = net.logits(a[:1]).reshape(8, 8, 78), net.logits(b[:1]).reshape(8, 8, 78)
    assert torch.allclose(la[4, 3], lb[4, 4], atol=1e-5)
    assert not torch.allclose(la[4, 3], la[0, 0], atol=1e-5)  # and it is a local pattern, not the same everywhere
    with pytest.raises(ValueError, match="one block of action components per board cell"):
        build_network((4, 4, 35), NVEC, "fcn", (16,))


def test_kl_from_matches_torch_and_ignores_what_the_mask_rules_out():
    torch.manual_seed(1)
    a, b = torch.randn(4, 16), torch.randn(4, 16)
    kl = MaskedCategorical(a, NVEC).kl_from(MaskedCategorical(b, NVEC))
    ref = sum(
        torch.distributions.kl_divergence(
            torch.distributions.Categorical(logits=pb), torch.distributions.Categorical(logits=pa)
        )
        for pa, pb in zip(torch.split(a, list(NVEC), dim=1), torch.split(b, list(NVEC), dim=1))
    )
    assert torch.allclose(kl, ref, atol=1e-5)
    assert torch.allclose(MaskedCategorical(a, NVEC).kl_from(MaskedCategorical(a, NVEC)), torch.zeros(4), atol=1e-6)
    # masked: one entry allowed in component 0 (no choice: KL 0), nothing in component 1 (0 too)
    mask = torch.ones(4, 16, dtype=torch.bool)
    mask[:, 0:4] = torch.tensor([False, True, False, False])
    mask[:, 4:8] = False
    km = MaskedCategorical(a, NVEC, mask).kl_from(MaskedCategorical(b, NVEC, mask))
    ref = sum(
        torch.distributions.kl_divergence(
            torch.distributions.Categorical(logits=pb), torch.distributions.Categorical(logits=pa)
        )
        for pa, pb in zip(torch.split(a, list(NVEC), dim=1)[2:], torch.split(b, list(NVEC), dim=1)[2:])
    )
    assert torch.allclose(km, ref, atol=1e-5)


def test_unknown_encoder_is_refused():
    with pytest.raises(ValueError, match="encoder"):
        ActorCritic(NetConfig("transformer", (8,), (4, 4, 35), NVEC))


def test_unmasked_matches_torch_categoricals():
    logits = torch.randn(5, 16)
    d = MaskedCategorical(logits, NVEC)
    acts = torch.tensor([[0, 1, 2, 3]] * 5)
    parts = torch.split(logits, list(NVEC), dim=1)
    ref_lp = sum(torch.distributions.Categorical(logits=p).log_prob(acts[:, i]) for i, p in enumerate(parts))
    ref_h = sum(torch.distributions.Categorical(logits=p).entropy() for p in parts)
    assert torch.allclose(d.log_prob(acts), ref_lp, atol=1e-5)
    assert torch.allclose(d.entropy(), ref_h, atol=1e-5)


def test_masked_entries_are_never_sampled_and_have_no_entropy():
    logits = torch.zeros(200, 16)
    mask = torch.zeros(200, 16, dtype=torch.bool)
    mask[:, [1, 4 + 2, 8 + 0, 8 + 3, 12 + 3]] = True
    d = MaskedCategorical(logits, NVEC, mask)
    s = d.sample(torch.Generator().manual_seed(0))
    assert (s[:, 0] == 1).all() and (s[:, 1] == 2).all() and (s[:, 3] == 3).all()
    assert set(s[:, 2].tolist()) <= {0, 3}
    ent = d.component_entropies()
    assert torch.allclose(ent[:, 0], torch.zeros(200), atol=1e-6)
    assert torch.allclose(ent[:, 2], torch.full((200,), float(np.log(2))), atol=1e-5)
    assert d.component_log_probs(torch.zeros((200, 4), dtype=torch.long))[0, 0] < MASKED_LOGIT / 2


def test_all_false_component_stays_a_distribution_without_gradient_or_entropy():
    logits = torch.randn(1, 16, requires_grad=True)
    mask = torch.zeros(1, 16, dtype=torch.bool)
    mask[0, 4 + 1] = True  # only the second component has something to decide
    d = MaskedCategorical(logits, NVEC, mask)
    acts = d.sample()
    assert acts.shape == (1, 4) and acts[0, 1] == 1
    assert torch.allclose(d.component_entropies(), torch.zeros(1, 4))
    lp = d.component_log_probs(acts)
    assert torch.allclose(lp[0, [0, 2, 3]], torch.full((3,), -float(np.log(4))))
    (lp.sum() + d.entropy().sum()).backward()
    assert torch.count_nonzero(logits.grad) == 0  # the one live component is certain: nothing to learn


def test_inverse_dynamics_shape():
    idm = InverseDynamics(NetConfig("mlp", (16,), (4, 4, 35), NVEC))
    assert idm(torch.zeros(2, 4, 4, 35), torch.zeros(2, 4, 4, 35)).shape == (2, 16)


def test_repeated_blocks_match_one_component_at_a_time():
    # GridNet's nvec repeats one cell's block; the grouped computation equals a per-component one
    nvec = (3, 2, 4) * 5
    torch.manual_seed(0)
    logits = torch.randn(6, sum(nvec))
    mask = torch.rand(6, sum(nvec)) > 0.4
    d = MaskedCategorical(logits, nvec, mask)
    acts = d.sample(torch.Generator().manual_seed(2))
    off, lp, ent = 0, torch.zeros(6), torch.zeros(6)
    for i, n in enumerate(nvec):
        m = mask[:, off : off + n]
        live = m.any(dim=1, keepdim=True)
        part = torch.where(m, logits[:, off : off + n], torch.full_like(logits[:, off : off + n], MASKED_LOGIT))
        part = torch.where(live, part, torch.zeros_like(part))
        logp = part - torch.logsumexp(part, dim=1, keepdim=True)
        assert (m | ~live).gather(1, acts[:, i : i + 1]).all()
        lp += logp.gather(1, acts[:, i : i + 1]).squeeze(1)
        ent -= torch.where(m, logp.exp() * logp, torch.zeros_like(logp)).sum(dim=1)
        off += n
    assert torch.allclose(d.log_prob(acts), lp, atol=1e-5)
    assert torch.allclose(d.entropy(), ent, atol=1e-5)
    assert d.mode().shape == acts.shape == (6, len(nvec))

"""Behaviour cloning: the actor-critic's policy network trained as a classifier on demonstrations.

The loss of a sample is the cross-entropy summed over the action components
(``-sum_i log pi(a_i | s)``, the paper's equation 1), with the sample's recorded
mask applied to the logits (``mask_logits``, on by default; off trains the raw
logits, which is what an unmasked A2C run samples from). Adam, mini-batches, a
validation split made of whole held-out games (so no game is in both), and per
epoch: training loss, validation loss, per-component and whole-action accuracy.
Training stops early when the validation loss has not improved for ``patience``
epochs; the best weights are kept. The value network is left as initialised.

**GridNet datasets** (:mod:`beclone.learn.demos`, one sample per cycle, a
command per cell) train the same :class:`~beclone.learn.model.ActorCritic` the
A2C trainer builds for a GridNet learner (``encoder``/``hidden`` as given), so
``a2c --init`` takes the checkpoint unchanged. The loss counts only the cells
holding an own idle unit, and there only the components the cell's type reads
(:func:`~beclone.learn.demos.gridnet_loss_weights`); the accuracies are reported
per kind of cell component (``val_acc_type``, ``val_acc_move``, ``val_acc_harvest``,
``val_acc_return``, ``val_acc_produce``, ``val_acc_produce_type``,
``val_acc_attack``, each over the labelled cells, empty where a kind never
occurs), and ``val_acc`` counts a sample right when every labelled component is.
Inverse dynamics is for the global representation only.

**Inverse dynamics** (behavioural cloning from observation, Torabi et al. 2018):
with ``inverse_dynamics``, an :class:`~beclone.learn.model.InverseDynamics` model
is first trained on ``idm_data`` (a labelled dataset recorded with next
observations) to predict the action from ``(state, state when it finished)``;
it then labels the demonstrations of ``data``, which need only observations,
next observations and masks (a ``state_only`` dataset, or a labelled one whose
labels are ignored and only used to report how many were recovered), and BC
trains on those inferred labels.

Run folder (see :mod:`beclone.learn.common`): ``config.json``, ``run.json``,
``metrics.csv`` (one row per epoch, ``phase`` ``idm`` or ``bc``),
``checkpoints/last.pt`` (resumable), ``final.pt`` (best weights).
"""

from __future__ import annotations

import json
import math
import time
from pathlib import Path
from typing import Any

import numpy as np
import torch

from beclone.learn.checkpoint import load_model, read_checkpoint, save_checkpoint
from beclone.learn.common import (
    ConfigError,
    MetricsLog,
    read_json,
    settings_hash,
    start_run,
    torch_threads,
    write_json,
)
from beclone.learn.configs import BCConfig
from beclone.learn.demos import (
    GRIDNET_COMPONENTS,
    Dataset,
    DatasetError,
    gridnet_loss_weights,
    load_dataset,
    merge_datasets,
    read_manifest,
    representation_nvec,
    sha256,
)
from beclone.learn.model import ActorCritic, InverseDynamics, MaskedCategorical, NetConfig, build_network


def _split(ds: Dataset, frac: float, seed: int) -> tuple[np.ndarray, np.ndarray]:
    n = len(ds)
    rng = np.random.default_rng(seed)
    games = np.unique(ds.game)
    if len(games) >= 2 and frac > 0:
        n_val = max(1, int(math.ceil(frac * len(games))))
        n_val = min(n_val, len(games) - 1)
        val_games = rng.permutation(games)[:n_val]
        val = np.isin(ds.game, val_games)
    else:
        val = np.zeros(n, bool)
        if frac > 0 and n >= 2:
            val[rng.permutation(n)[: max(1, int(frac * n))]] = True
    return np.flatnonzero(~val), np.flatnonzero(val)


def _sample_loss(dist: MaskedCategorical, acts: torch.Tensor, weights: torch.Tensor | None) -> torch.Tensor:
    """Per-sample loss: minus the summed log-probabilities of the (weighted) components."""
    lp = dist.component_log_probs(acts)
    return -(lp * weights).sum(dim=1) if weights is not None else -lp.sum(dim=1)


def _evaluate(
    forward, nvec, tensors, idx: np.ndarray, mask_logits: bool, batch: int, groups: list[np.ndarray] | None = None
) -> dict[str, float | None]:
    """Mean loss and accuracies of ``forward`` on the rows ``idx``.

    ``acc_<i>`` is the accuracy of the components in ``groups[i]`` (default: one
    group per component) over the entries that carry a label (weight > 0), None
    where no entry does; ``acc`` counts a sample right when all its labelled
    components are.
    """
    if len(idx) == 0:
        return {}
    n_comp = len(nvec)
    groups = groups if groups is not None else [np.array([i]) for i in range(n_comp)]
    loss_sum, correct, counted, exact = 0.0, np.zeros(n_comp), np.zeros(n_comp), 0
    weighted = "weights" in tensors
    with torch.no_grad():
        for s in range(0, len(idx), batch):
            b = torch.as_tensor(idx[s : s + batch])
            logits = forward(tensors, b)
            dist = MaskedCategorical(logits, nvec, tensors["masks"][b] if mask_logits else None)
            acts = tensors["actions"][b]
            w = tensors["weights"][b] if weighted else None
            loss_sum += float(_sample_loss(dist, acts, w).sum())
            hit = dist.mode() == acts
            if w is None:
                correct += hit.sum(dim=0).numpy()
                counted += len(b)
                exact += int(hit.all(dim=1).sum())
            else:
                live = w > 0
                correct += (hit & live).sum(dim=0).numpy()
                counted += live.sum(dim=0).numpy()
                exact += int((hit | ~live).all(dim=1).sum())
    n = len(idx)
    out: dict[str, float | None] = {"loss": loss_sum / n, "acc": exact / n}
    for i, g in enumerate(groups):
        c = float(counted[g].sum())
        out[f"acc_{i}"] = float(correct[g].sum() / c) if c > 0 else None
    return out


def _fit(
    module: torch.nn.Module,
    forward,
    tensors: dict[str, torch.Tensor],
    train_idx: np.ndarray,
    val_idx: np.ndarray,
    cfg: BCConfig,
    epochs: int,
    phase: str,
    log: MetricsLog,
    names: list[str],
    on_epoch=None,
    start_epoch: int = 0,
    optimizer: torch.optim.Optimizer | None = None,
    progress: dict[str, Any] | None = None,
    groups: list[np.ndarray] | None = None,
) -> dict[str, Any]:
    """Mini-batch Adam with early stopping on the validation loss; returns the best epoch's figures.

    ``on_epoch(epoch, optimizer, progress)`` is called after every epoch with what a resumed
    run needs to go on exactly as an uninterrupted one (``progress``: the best loss, weights
    and figures so far, the epochs without improvement, the shuffling generator's state);
    passing that ``progress`` back with ``start_epoch`` resumes.
    """
    nvec = module.nvec
    opt = optimizer or torch.optim.Adam(module.parameters(), lr=cfg.lr)
    gen = torch.Generator().manual_seed(cfg.seed + 7919 * (phase == "idm"))
    best_loss, best_state, best_row, stale = math.inf, None, {}, 0
    if progress is not None:
        if progress.get("best_loss") is not None:
            best_loss = float(progress["best_loss"])
        best_state = progress.get("best_state")
        best_row = dict(progress.get("best_row") or {})
        stale = int(progress.get("stale", 0))
        if progress.get("generator") is not None:
            gen.set_state(progress["generator"])
    if stale >= cfg.patience:
        epochs = start_epoch  # the run had already stopped early
    bar = None
    if cfg.progress:
        from tqdm import tqdm

        bar = tqdm(total=epochs, initial=start_epoch, desc=phase, unit="epoch")
    train_t = torch.as_tensor(train_idx)
    for epoch in range(start_epoch, epochs):
        t0 = time.perf_counter()
        module.train()
        perm = train_t[torch.randperm(len(train_t), generator=gen)]
        total, seen = 0.0, 0
        for s in range(0, len(perm), cfg.batch_size):
            b = perm[s : s + cfg.batch_size]
            logits = forward(tensors, b)
            dist = MaskedCategorical(logits, nvec, tensors["masks"][b] if cfg.mask_logits else None)
            w = tensors["weights"][b] if "weights" in tensors else None
            loss = _sample_loss(dist, tensors["actions"][b], w).mean()
            opt.zero_grad()
            loss.backward()
            opt.step()
            total += loss.item() * len(b)
            seen += len(b)
        module.eval()
        tr = _evaluate(forward, nvec, tensors, train_idx, cfg.mask_logits, 4096, groups)
        va = _evaluate(forward, nvec, tensors, val_idx, cfg.mask_logits, 4096, groups) or tr
        row = {"phase": phase, "epoch": epoch + 1, "train_loss": total / max(seen, 1), "val_loss": va["loss"]}
        row["val_acc"] = va["acc"]
        for i, name in enumerate(names):
            row[f"val_acc_{name}"] = va[f"acc_{i}"]
        row["train_acc"] = tr["acc"]
        row["seconds"] = time.perf_counter() - t0
        log.log(row, step_key="epoch")
        improved = va["loss"] < best_loss - 1e-6
        if improved:
            best_loss = va["loss"]
            best_state = {k: v.detach().clone() for k, v in module.state_dict().items()}
            best_row = dict(row)
            stale = 0
        else:
            stale += 1
        if on_epoch is not None:
            on_epoch(
                epoch + 1,
                opt,
                {
                    "best_loss": best_loss if math.isfinite(best_loss) else None,
                    "best_state": best_state,
                    "best_row": best_row,
                    "stale": stale,
                    "generator": gen.get_state(),
                },
            )
        if bar is not None:
            bar.update(1)
            bar.set_postfix(val_loss=f"{va['loss']:.3f}", val_acc=f"{va['acc']:.3f}")
        if stale >= cfg.patience:
            break
    if bar is not None:
        bar.close()
    if best_state is not None:
        module.load_state_dict(best_state)
    return best_row


def _tensors(ds: Dataset, actions: np.ndarray | None) -> dict[str, torch.Tensor]:
    t = {"obs": torch.as_tensor(ds.obs), "masks": torch.as_tensor(ds.masks)}
    if actions is not None:
        t["actions"] = torch.as_tensor(actions, dtype=torch.int64)
    if ds.next_obs is not None:
        t["next_obs"] = torch.as_tensor(ds.next_obs)
    return t


def infer_actions(idm: InverseDynamics, ds: Dataset, batch: int = 4096) -> np.ndarray:
    """The inverse-dynamics model's labels (most likely allowed action) for a dataset with next_obs."""
    if ds.next_obs is None:
        raise DatasetError(
            f"dataset {ds.manifest.get('maps')}: inverse dynamics needs next observations (demos --next-obs)"
        )
    out = []
    with torch.no_grad():
        for s in range(0, len(ds), batch):
            o = torch.as_tensor(ds.obs[s : s + batch])
            n = torch.as_tensor(ds.next_obs[s : s + batch])
            m = torch.as_tensor(ds.masks[s : s + batch])
            out.append(MaskedCategorical(idm(o, n), idm.nvec, m).mode().numpy())
    return np.concatenate(out) if out else np.zeros((0, len(idm.nvec)), np.int64)


def train_inverse_dynamics(
    cfg: BCConfig, ds: Dataset, log: MetricsLog, names: list[str]
) -> tuple[InverseDynamics, dict]:
    """Fit an inverse-dynamics model on a labelled dataset with next observations."""
    if ds.actions is None or ds.next_obs is None:
        raise DatasetError(
            f"inverse dynamics: dataset {cfg.idm_data or cfg.data} needs actions and next observations "
            "(record it with demos --next-obs and without --state-only)"
        )
    rep = ds.manifest["representation"]
    net_cfg = NetConfig("mlp", tuple(cfg.hidden), tuple(rep["observation_shape"]), tuple(rep["action_nvec"]))
    torch.manual_seed(cfg.seed + 1)
    idm = InverseDynamics(net_cfg)
    tensors = _tensors(ds, ds.actions)
    train_idx, val_idx = _split(ds, cfg.val_fraction, cfg.seed)

    def forward(t, b):
        return idm(t["obs"][b], t["next_obs"][b])

    best = _fit(idm, forward, tensors, train_idx, val_idx, cfg, cfg.idm_epochs, "idm", log, names)
    idm.eval()
    return idm, best


#: What a run writes in its folder (removed when ``force`` redoes it with other settings).
RUN_OUTPUTS = ("checkpoints", "final.pt", "summary.json", "metrics.csv")


def dataset_digest(manifest: dict[str, Any]) -> str:
    """A dataset's content digest: the sha256 of its shards' checksums (part of BC's settings)."""
    return settings_hash({"shards": manifest.get("shards", []), "representation": manifest.get("representation")})


def run(cfg: BCConfig) -> dict[str, Any]:
    """Train by behaviour cloning; returns a summary (also written to ``out/summary.json``)."""
    if cfg.epochs < 1 or cfg.batch_size < 1 or not (0 <= cfg.val_fraction < 1):
        raise ConfigError("bc: fields 'epochs' and 'batch_size' must be positive and 'val_fraction' in [0, 1)")
    torch_threads(cfg.threads)
    torch.manual_seed(cfg.seed)
    ds = load_dataset(cfg.data)
    if cfg.extra_data:
        rep0 = ds.manifest["representation"]
        ds = merge_datasets(ds, [load_dataset(d, rep0) for d in cfg.extra_data], list(cfg.extra_data))
    if len(ds) == 0:
        raise DatasetError(f"dataset {cfg.data}: holds no samples; record more games or keep more action types")
    rep = ds.manifest["representation"]
    nvec = representation_nvec(rep)
    groups = None
    if rep.get("name") == "global":
        names = ["x", "y", "action", "parameter"]
    elif rep.get("name") == "gridnet":
        # one accuracy per kind of cell component, over the cells that carry a label
        names = list(GRIDNET_COMPONENTS)
        groups = [np.arange(k, len(nvec), len(names)) for k in range(len(names))]
    else:
        names = [str(i) for i in range(len(nvec))]
    if len(names) > 8 and groups is None:
        names = [str(i) for i in range(len(nvec))]
    if rep.get("name") == "gridnet" and cfg.inverse_dynamics:
        raise ConfigError("bc: field 'inverse_dynamics' is not supported for gridnet datasets")
    inputs = {"data": dataset_digest(ds.manifest)}
    for i, d in enumerate(cfg.extra_data):
        inputs[f"extra_data[{i}]"] = dataset_digest(read_manifest(d))
    if cfg.init:
        inputs["init"] = sha256(cfg.init)
    if cfg.idm_data:
        inputs["idm_data"] = dataset_digest(read_manifest(cfg.idm_data))
    folder, state = start_run(cfg.out, cfg, [cfg.seed], stage="bc", inputs=inputs, outputs=RUN_OUTPUTS)
    if state == "same" and (folder / "summary.json").is_file() and (folder / "final.pt").is_file():
        return read_json(folder / "summary.json", "bc summary")
    last = folder / "checkpoints" / "last.pt"
    resume_state = read_checkpoint(last) if (cfg.resume and last.is_file()) else None
    log = MetricsLog(folder / "metrics.csv", resume=resume_state is not None)
    summary: dict[str, Any] = {"samples": len(ds), "data": cfg.data, "extra_data": list(cfg.extra_data)}
    labels = ds.actions
    if cfg.inverse_dynamics:
        idm_ds = load_dataset(cfg.idm_data, rep) if cfg.idm_data else ds
        idm, idm_best = train_inverse_dynamics(cfg, idm_ds, log, names)
        labels = infer_actions(idm, ds)
        summary["idm"] = {"best_epoch": idm_best, "trained_on": cfg.idm_data or cfg.data}
        if ds.actions is not None:
            hit = labels == ds.actions
            summary["idm"]["recovered_actions"] = float(hit.all(axis=1).mean())
            summary["idm"]["recovered_by_component"] = {n: float(hit[:, i].mean()) for i, n in enumerate(names)}
    if labels is None:
        raise DatasetError(f"dataset {cfg.data}: has no action labels; use --inverse-dynamics with --idm-data")
    if cfg.init:
        model, _ = load_model(cfg.init, rep)
    else:
        model = build_network(rep["observation_shape"], nvec, cfg.encoder, cfg.hidden)
    tensors = _tensors(ds, labels)
    if rep.get("name") == "gridnet":
        tensors["weights"] = torch.as_tensor(gridnet_loss_weights(labels, ds.masks, int(rep["n_cells"])))
    train_idx, val_idx = _split(ds, cfg.val_fraction, cfg.seed)
    optimizer = torch.optim.Adam(model.parameters(), lr=cfg.lr)
    start_epoch, progress = 0, None
    if resume_state is not None and resume_state["meta"].get("phase") == "bc":
        model.load_state_dict(resume_state["state_dict"])
        if "optimizer" in resume_state:
            optimizer.load_state_dict(resume_state["optimizer"])
        meta = resume_state["meta"]
        start_epoch = int(meta.get("epoch", 0))
        log.rows = [r for r in log.rows if r.get("phase") != "bc" or int(r.get("epoch", 0)) <= start_epoch]
        progress = {k: meta.get(k) for k in ("best_loss", "best_state", "stale", "generator")}
        progress["best_row"] = json.loads(meta["best_row"]) if meta.get("best_row") else {}

    def forward(t, b):
        return model.logits(t["obs"][b])

    def on_epoch(epoch: int, opt, now: dict[str, Any]) -> None:
        # everything a resumed run needs to finish as an uninterrupted one would
        meta = {"phase": "bc", "epoch": epoch, **{k: v for k, v in now.items() if k != "best_row"}}
        meta["best_row"] = json.dumps(now["best_row"])
        save_checkpoint(last, model, rep, optimizer=opt, meta=meta)

    best_row = _fit(
        model,
        forward,
        tensors,
        train_idx,
        val_idx,
        cfg,
        cfg.epochs,
        "bc",
        log,
        names,
        on_epoch,
        start_epoch,
        optimizer,
        progress,
        groups,
    )
    log.close()
    final = save_checkpoint(
        folder / "final.pt",
        model,
        rep,
        meta={"method": "bc", "data": cfg.data, "seed": cfg.seed, "mask_logits": cfg.mask_logits, "best": best_row},
    )
    summary.update({"best": best_row, "checkpoint": str(final), "train": len(train_idx), "val": len(val_idx)})
    write_json(Path(folder) / "summary.json", summary)
    return summary


def model_for(path: str) -> ActorCritic:
    """The network of a BC (or any) checkpoint."""
    return load_model(path)[0]

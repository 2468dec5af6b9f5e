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
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np
import torch

from beclone.config import ConfigError
from beclone.fsutil import file_sha256
from beclone.learn.checkpoint import load_model, read_checkpoint, save_checkpoint
from beclone.learn.common import (
    MetricsLog,
    read_json,
    settings_hash,
    start_run,
    torch_threads,
    write_json,
)
from beclone.learn.configs import BCConfig, bc_settings_problem
from beclone.learn.datasets import balance_loss_weights
from beclone.learn.demos import (
    GRIDNET_COMPONENTS,
    Dataset,
    DatasetError,
    gridnet_loss_weights,
    load_dataset,
    load_datasets,
    merge_datasets,
    read_manifest,
    representation_nvec,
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


@dataclass
class _Part:
    """The samples of one board size: tensors, the action layout, the train and validation rows.

    ``groups[i]`` lists the action components that accuracy ``i`` is over.
    """

    board: str
    tensors: dict[str, torch.Tensor]
    nvec: tuple[int, ...]
    train_idx: np.ndarray
    val_idx: np.ndarray
    groups: list[np.ndarray]


def _evaluate(forward, parts: list[_Part], rows: str, mask_logits: bool, batch: int) -> dict[str, float | None]:
    """Mean loss and accuracies of ``forward`` on the ``rows`` ("train_idx" or "val_idx") of every part.

    ``acc_<i>`` is the accuracy of the components in ``groups[i]`` over the entries
    that carry a label (weight > 0), None where no entry does; ``acc`` counts a
    sample right when all its labelled components are. Parts (board sizes) count
    by their samples.
    """
    n_groups = len(parts[0].groups)
    loss_sum, exact, n = 0.0, 0, 0
    correct, counted = np.zeros(n_groups), np.zeros(n_groups)
    for part in parts:
        idx = getattr(part, rows)
        if len(idx) == 0:
            continue
        tensors, nvec = part.tensors, part.nvec
        n_comp = len(nvec)
        c_comp, n_of = np.zeros(n_comp), np.zeros(n_comp)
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
                    c_comp += hit.sum(dim=0).numpy()
                    n_of += len(b)
                    exact += int(hit.all(dim=1).sum())
                else:
                    live = w > 0
                    c_comp += (hit & live).sum(dim=0).numpy()
                    n_of += live.sum(dim=0).numpy()
                    exact += int((hit | ~live).all(dim=1).sum())
        for i, g in enumerate(part.groups):
            correct[i] += c_comp[g].sum()
            counted[i] += n_of[g].sum()
        n += len(idx)
    if n == 0:
        return {}
    out: dict[str, float | None] = {"loss": loss_sum / n, "acc": exact / n}
    for i in range(n_groups):
        out[f"acc_{i}"] = float(correct[i] / counted[i]) if counted[i] > 0 else None
    return out


def _fit(
    module: torch.nn.Module,
    forward,
    parts: list[_Part],
    cfg: BCConfig,
    epochs: int,
    phase: str,
    log: MetricsLog,
    names: list[str],
    on_epoch=None,
    start_epoch: int = 0,
    optimizer: torch.optim.Optimizer | None = None,
    progress: dict[str, Any] | None = None,
) -> dict[str, Any]:
    """Mini-batch Adam with early stopping on the validation loss; returns the best epoch's figures.

    Every mini-batch holds samples of one part (one board size); with several parts an
    epoch goes through all of them, the batches of the different sizes in a shuffled order.

    ``on_epoch(epoch, optimizer, progress)`` is called after every epoch with what a resumed
    run needs to go on exactly as an uninterrupted one (``progress``: the best loss, weights
    and figures so far, the epochs without improvement, the shuffling generator's state);
    passing that ``progress`` back with ``start_epoch`` resumes.
    """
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
    train_ts = [torch.as_tensor(p.train_idx) for p in parts]
    for epoch in range(start_epoch, epochs):
        t0 = time.perf_counter()
        module.train()
        batches = []
        for k, train_t in enumerate(train_ts):
            perm = train_t[torch.randperm(len(train_t), generator=gen)]
            batches += [(k, perm[s : s + cfg.batch_size]) for s in range(0, len(perm), cfg.batch_size)]
        if len(parts) > 1:
            batches = [batches[i] for i in torch.randperm(len(batches), generator=gen).tolist()]
        total, seen = 0.0, 0
        for k, b in batches:
            tensors, nvec = parts[k].tensors, parts[k].nvec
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
        tr = _evaluate(forward, parts, "train_idx", cfg.mask_logits, 4096)
        va = _evaluate(forward, parts, "val_idx", cfg.mask_logits, 4096) or tr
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
    train_idx, val_idx = _split(ds, cfg.val_fraction, cfg.seed)
    groups = [np.array([i]) for i in range(len(idm.nvec))]
    part = _Part("", _tensors(ds, ds.actions), tuple(idm.nvec), train_idx, val_idx, groups)

    def forward(t, b):
        return idm(t["obs"][b], t["next_obs"][b])

    best = _fit(idm, forward, [part], cfg, cfg.idm_epochs, "idm", log, names)
    idm.eval()
    return idm, best


#: What a run writes in its folder (removed when ``force`` redoes it with other settings).
RUN_OUTPUTS = ("checkpoints", "final.pt", "summary.json", "metrics.csv")


def dataset_digest(manifest: dict[str, Any]) -> str:
    """A dataset's content digest: the sha256 of its shards' checksums (part of BC's settings)."""
    content = {"shards": manifest.get("shards", []), "representation": manifest.get("representation")}
    if "boards" in manifest:  # one dataset per board size
        content["boards"] = [{"representation": b["representation"], "shards": b["shards"]} for b in manifest["boards"]]
    return settings_hash(content)


def _board(ds: Dataset) -> str:
    h, w = ds.manifest["representation"]["observation_shape"][:2]
    return f"{w}x{h}"


def _by_board(cfg: BCConfig) -> list[Dataset]:
    """``data`` and ``extra_data``, one dataset per board size (each size's datasets merged), first size first.

    Datasets of one size must share the representation (as DAgger's aggregation
    always has); datasets of several sizes need the fcn encoder, the one network
    that reads boards of any size, and the same representation and cell layout.
    """
    found: dict[str, list[tuple[str, Dataset]]] = {}
    for name in (cfg.data, *cfg.extra_data):
        for ds in load_datasets(name):
            found.setdefault(_board(ds), []).append((name, ds))
    merged = []
    for items in found.values():
        (_, first), rest = items[0], items[1:]
        merged.append(merge_datasets(first, [d for _, d in rest], [n for n, _ in rest]))
    if len(merged) > 1:
        sizes = ", ".join(found)
        encoder = cfg.encoder
        if cfg.init:
            encoder = read_checkpoint(cfg.init)["net"].get("encoder", encoder)
        if encoder != "fcn":
            where = f"the network of init {cfg.init}" if cfg.init else "field 'encoder'"
            raise ConfigError(
                f"bc: the datasets hold boards of several sizes ({sizes}), but {where} is {encoder!r}, which "
                "reads one board size; use encoder 'fcn' (fully convolutional, GridNet) or maps of one size"
            )
        rep0 = merged[0].manifest["representation"]
        for ds in merged[1:]:
            rep = ds.manifest["representation"]
            for key in ("name", "version", "cell_nvec", "options"):
                if rep.get(key) != rep0.get(key):
                    raise DatasetError(
                        f"dataset {cfg.data}: its {_board(ds)} boards were recorded with representation "
                        f"{key}={rep.get(key)!r}, its {_board(merged[0])} boards with {rep0.get(key)!r}"
                    )
        if cfg.inverse_dynamics:
            raise ConfigError(f"bc: field 'inverse_dynamics' needs a dataset of one board size, not {sizes}")
    return merged


def run(cfg: BCConfig) -> dict[str, Any]:
    """Train by behaviour cloning; returns a summary (also written to ``out/summary.json``)."""
    problem = bc_settings_problem(asdict(cfg))
    if problem:
        raise ConfigError(f"bc: {problem}")
    torch_threads(cfg.threads)
    torch.manual_seed(cfg.seed)
    boards = _by_board(cfg)
    ds = boards[0]
    if sum(len(d) for d in boards) == 0:
        raise DatasetError(f"dataset {cfg.data}: holds no samples; record more games or keep more action types")
    rep = ds.manifest["representation"]
    nvec = representation_nvec(rep)
    gridnet = rep.get("name") == "gridnet"
    if rep.get("name") == "global":
        names = ["x", "y", "action", "parameter"]
    elif gridnet:
        # one accuracy per kind of cell component, over the cells that carry a label
        names = list(GRIDNET_COMPONENTS)
    else:
        names = [str(i) for i in range(len(nvec))]

    def groups_of(nvec: list[int]) -> list[np.ndarray]:
        if gridnet:
            return [np.arange(k, len(nvec), len(names)) for k in range(len(names))]
        return [np.array([i]) for i in range(len(nvec))]

    if gridnet and cfg.inverse_dynamics:
        raise ConfigError("bc: field 'inverse_dynamics' is not supported for gridnet datasets")
    inputs = {"data": dataset_digest(read_manifest(cfg.data))}
    for i, d in enumerate(cfg.extra_data):
        inputs[f"extra_data[{i}]"] = dataset_digest(read_manifest(d))
    if cfg.init:
        inputs["init"] = file_sha256(cfg.init)
    if cfg.idm_data:
        inputs["idm_data"] = dataset_digest(read_manifest(cfg.idm_data))
    folder, state = start_run(cfg.out, cfg, [cfg.seed], stage="bc", inputs=inputs, outputs=RUN_OUTPUTS)
    if state == "same" and (folder / "summary.json").is_file() and (folder / "final.pt").is_file():
        return read_json(folder / "summary.json", "bc summary")
    last = folder / "checkpoints" / "last.pt"
    resume_state = read_checkpoint(last) if (cfg.resume and last.is_file()) else None
    log = MetricsLog(folder / "metrics.csv", resume=resume_state is not None)
    summary: dict[str, Any] = {
        "samples": sum(len(d) for d in boards),
        "data": cfg.data,
        "extra_data": list(cfg.extra_data),
    }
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
    parts = []
    for k, d in enumerate(boards):
        d_rep = d.manifest["representation"]
        d_labels = labels if k == 0 else d.actions
        tensors = _tensors(d, d_labels)
        if gridnet:
            weights = gridnet_loss_weights(d_labels, d.masks, int(d_rep["n_cells"]))
            if cfg.type_balance:
                weights = balance_loss_weights(weights, d_labels, int(d_rep["n_cells"]), cfg.type_balance)
            tensors["weights"] = torch.as_tensor(weights)
        d_nvec = tuple(representation_nvec(d_rep))
        parts.append(_Part(_board(d), tensors, d_nvec, *_split(d, cfg.val_fraction, cfg.seed), groups_of(d_nvec)))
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
        model, forward, parts, cfg, cfg.epochs, "bc", log, names, on_epoch, start_epoch, optimizer, progress
    )
    log.close()
    final = save_checkpoint(
        folder / "final.pt",
        model,
        rep,
        meta={"method": "bc", "data": cfg.data, "seed": cfg.seed, "mask_logits": cfg.mask_logits, "best": best_row},
    )
    summary.update(
        {
            "best": best_row,
            "checkpoint": str(final),
            "train": sum(len(p.train_idx) for p in parts),
            "val": sum(len(p.val_idx) for p in parts),
        }
    )
    if len(parts) > 1:
        # the best network's figures on each board size apart
        model.eval()
        summary["boards"] = {}
        for p in parts:
            va = _evaluate(forward, [p], "val_idx", cfg.mask_logits, 4096) or _evaluate(
                forward, [p], "train_idx", cfg.mask_logits, 4096
            )
            summary["boards"][p.board] = {
                "samples": len(p.train_idx) + len(p.val_idx),
                "train": len(p.train_idx),
                "val": len(p.val_idx),
                "val_loss": va.get("loss"),
                "val_acc": va.get("acc"),
            }
    write_json(Path(folder) / "summary.json", summary)
    return summary


def model_for(path: str) -> ActorCritic:
    """The network of a BC (or any) checkpoint."""
    return load_model(path)[0]

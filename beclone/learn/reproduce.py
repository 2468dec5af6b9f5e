"""The paper's Table 3: HA (A2C from scratch) and BeClone (A2C from BC) on the three harvest maps.

:func:`run` does, in ``out``:

1. per map: demonstrations of the experts against Idle (``demos/<map>``), then
   behaviour cloning (``bc/<map>-<masking>/final.pt``); both are reused when their
   folders hold the output of the same settings;
2. the grid of runs, one folder per run ``runs/<map>-<method>-s<seed>`` (``method``
   is ``ha``, ``bc`` or ``beclone``, with ``+mask`` for the masked variant and
   ``+unit`` for unit-level masks), spread over ``workers`` processes
   (``backend="local"``) or a Ray cluster (``backend="ray"``). ``ha`` runs A2C with
   the settings of :attr:`ReproduceConfig.ha`, ``beclone`` with those of
   :attr:`ReproduceConfig.beclone` from the BC weights, and ``bc`` evaluates the BC
   weights alone (zero A2C steps, ``beclone``'s evaluation settings). Run ``s`` is
   evaluated on its own episodes: seeds ``eval_seed + 1000 s`` onwards;
3. the reports, rebuilt from the run folders alone (:func:`build_reports`):
   ``table3.csv`` (one row per run: ``map,method,seed,steps,episodes,t_first_harvest,
   harvest_episodes,t_first_return,return_episodes,r,returned``, empty where never),
   ``table3.md`` (mean ± standard deviation over seeds, the paper's numbers, the
   ceiling, the demonstrations' experts and the settings of every row) and
   ``curve-<map>.png`` (training r against timesteps, one line per method, mean over
   seeds).

Every stage's folder records the settings that determine its output
(``settings.json``, see :mod:`beclone.learn.common`). A finished run of the same
settings is kept, an interrupted one resumes, and a folder that holds the output of
other settings is refused, naming the setting that differs, unless ``force``
asks to redo that stage.
"""

from __future__ import annotations

import csv
import io
import math
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import asdict, dataclass, field, fields, replace
from pathlib import Path
from typing import Any

from beclone.config import ConfigError
from beclone.errors import BecloneError
from beclone.fsutil import atomic_file, write_atomic
from beclone.learn.common import (
    RunFolderError,
    read_json,
    read_metrics,
    read_settings,
    settings_hash,
    settings_of,
    start_run,
    write_json,
)
from beclone.learn.configs import PLAY_MODES, A2CConfig
from beclone.learn.evaluate import PAPER_TABLE3, ceiling, expert_scores, fmt

CSV_FIELDS = (
    "map",
    "method",
    "seed",
    "play",
    "steps",
    "episodes",
    "t_first_harvest",
    "harvest_episodes",
    "t_first_return",
    "return_episodes",
    "r",
    "returned",
)
BACKENDS = ("local", "ray")
METHODS = ("ha", "bc", "beclone")
#: A2C fields the grid sets for every run (not taken from the nested A2C settings).
GRID_SET = ("map", "out", "seed", "init", "masking", "unit_masks", "progress", "force", "resume")
#: Seeds between the evaluation episodes of two training seeds.
EVAL_SEED_STRIDE = 1000


@dataclass(frozen=True)
class ReproduceConfig:
    """The experiment grid (``beclone reproduce --help`` shows the same fields)."""

    #: Maps (paper short names 4x4/6x6/8x8 or map files).
    maps: tuple[str, ...] = ("4x4", "6x6", "8x8")
    #: Training seeds; each runs every method.
    seeds: tuple[int, ...] = (1, 2, 3)
    #: ha (A2C from scratch), bc (the BC weights alone) and/or beclone (A2C from the BC weights).
    methods: tuple[str, ...] = METHODS
    #: Masking variants to run: off = the paper's unmasked training, on = masked.
    masking: tuple[bool, ...] = (False,)
    #: Output folder.
    out: str = "runs/reproduce"
    #: Parallel runs (local backend).
    workers: int = 2
    #: Where runs go: local (processes) or ray.
    backend: str = "local"
    #: Ray cluster address for backend ray (empty: start or join a local one).
    ray_address: str = ""
    #: Demonstration experts (each plays demo_games games against Idle).
    experts: tuple[str, ...] = ("WorkerRush", "WorkerDefense")
    #: Demonstration games per expert.
    demo_games: int = 100
    #: Demonstrated action types kept.
    keep_types: tuple[str, ...] = ("move", "harvest", "return")
    #: Experts play only the commands the learner can give (see DemoConfig.restrict).
    restrict_demos: bool = True
    #: Withhold each expert command with this probability while recording (DemoConfig.skip_prob).
    skip_prob: float = 0.0
    #: Unit-level masks in A2C and evaluation (see unitmask.py); labelled ``+unit``.
    unit_masks: bool = False
    #: Behaviour cloning epochs (the network is beclone's ``hidden``/``encoder``).
    bc_epochs: int = 30
    #: A2C settings of the HA runs (the grid sets map, out, seed, init, masking and unit_masks).
    ha: A2CConfig = field(default_factory=A2CConfig)
    #: A2C settings of the BeClone runs; the BC-only rows use its evaluation settings.
    beclone: A2CConfig = field(default_factory=A2CConfig)
    #: Show a progress bar.
    progress: bool = False
    #: Redo the stages whose folders hold the output of other settings (their outputs are replaced).
    force: bool = False

    def with_a2c(self, **values: Any) -> ReproduceConfig:
        """This grid with A2C fields set for both methods."""
        return replace(self, ha=replace(self.ha, **values), beclone=replace(self.beclone, **values))

    def method_config(self, method: str) -> A2CConfig:
        return self.ha if method == "ha" else self.beclone


CEILING_HARVESTER = "beclone.learn.evaluate:CeilingHarvester"
#: Named settings of the grid; ``paper`` is the defaults (the paper's Table 2 for both methods).
#: ``plus``: the CeilingHarvester expert with noise injection, masks, and fine-tuning
#: settings for BeClone (a small learning rate and entropy, critic warm-up, so that A2C
#: keeps what BC learned); HA keeps the paper's from-scratch settings (lr 7e-4, entropy
#: 0.1, no warm-up), which are made for a network that starts from nothing.
RECIPES: dict[str, dict[str, Any]] = {
    "paper": {},
    "plus": {
        "experts": (CEILING_HARVESTER,),
        "skip_prob": 0.3,
        "demo_games": 20,
        "masking": (True,),
        "unit_masks": True,
        "beclone.lr": 1e-5,
        "beclone.entropy_coef": 0.01,
        "beclone.value_warmup": 8000,
    },
}


def recipe_config(recipe: str = "paper", **overrides: Any) -> ReproduceConfig:
    """A :class:`ReproduceConfig` with a recipe's settings; ``overrides`` win over the recipe.

    Keys are grid fields, A2C fields (set for both methods) or ``ha.FIELD`` /
    ``beclone.FIELD`` (one method; these win over the shared ones).
    """
    if recipe not in RECIPES:
        raise ConfigError(f"reproduce: field 'recipe' is {recipe!r}, expected one of {sorted(RECIPES)}")
    grid_fields = {f.name for f in fields(ReproduceConfig)} - {"ha", "beclone"}
    a2c_fields = {f.name for f in fields(A2CConfig)} - set(GRID_SET)

    def split(source: dict[str, Any]) -> tuple[dict, dict, dict[str, dict]]:
        grid: dict[str, Any] = {}
        shared: dict[str, Any] = {}
        per: dict[str, dict[str, Any]] = {"ha": {}, "beclone": {}}
        for k, v in source.items():
            method, dot, name = k.partition(".")
            if dot and method in per and name in a2c_fields:
                per[method][name] = v
            elif not dot and k in grid_fields:
                grid[k] = v
            elif not dot and k in a2c_fields:
                shared[k] = v
            else:
                raise ConfigError(
                    f"reproduce: setting {k!r} is unknown; expected a grid field, an A2C field or ha.FIELD/beclone.FIELD"
                )
        return grid, shared, per

    rg, rs, rp = split(RECIPES[recipe])
    og, os_, op = split(overrides)
    # the recipe's shared, then its per-method settings; then explicit shared, then explicit per-method ones
    return ReproduceConfig(
        **(rg | og),
        ha=A2CConfig(**(rs | rp["ha"] | os_ | op["ha"])),
        beclone=A2CConfig(**(rs | rp["beclone"] | os_ | op["beclone"])),
    )


def overrides_from_table(table: dict[str, Any], where: str) -> dict[str, Any]:
    """:func:`recipe_config` overrides from a TOML table, each value checked against its field.

    Top-level keys are grid fields or A2C fields (both methods); tables ``[ha]`` and
    ``[beclone]`` hold one method's A2C fields; ``recipe`` names the recipe (returned
    under that key).
    """
    from beclone.config import from_table

    grid_fields = {f.name for f in fields(ReproduceConfig)} - {"ha", "beclone"}
    a2c_fields = {f.name for f in fields(A2CConfig)} - set(GRID_SET)
    out: dict[str, Any] = {}
    for k, v in table.items():
        if k == "recipe":
            if v not in RECIPES:
                raise ConfigError(f"{where}: field 'recipe' is {v!r}, expected one of {', '.join(sorted(RECIPES))}")
            out[k] = v
        elif k in ("ha", "beclone"):
            if not isinstance(v, dict):
                raise ConfigError(f"{where}: field {k!r} is {v!r}, expected a table of A2C settings")
            bad = sorted(set(v) & set(GRID_SET))
            if bad:
                raise ConfigError(f"{where} [{k}]: field {bad[0]!r} is set by the grid, not per method")
            checked = from_table(A2CConfig, v, f"{where} [{k}]")
            out.update({f"{k}.{name}": getattr(checked, name) for name in v})
        elif k in grid_fields:
            out[k] = getattr(from_table(ReproduceConfig, {k: v}, where), k)
        elif k in a2c_fields:
            out[k] = getattr(from_table(A2CConfig, {k: v}, where), k)
        else:
            raise ConfigError(
                f"{where}: field {k!r} is unknown; expected a grid field, an A2C field, 'recipe', [ha] or [beclone]"
            )
    return out


def _method_label(method: str, masking: bool, unit_masks: bool = False) -> str:
    return method + ("+mask" if masking else "") + ("+unit" if unit_masks else "")


def run_name(map_name: str, method: str, masking: bool, seed: int, unit_masks: bool = False) -> str:
    return f"{map_name.replace('/', '_')}-{_method_label(method, masking, unit_masks)}-s{seed}"


def _demo_config(cfg: ReproduceConfig, map_name: str):
    from beclone.learn.demos import DemoConfig

    return DemoConfig(
        out=str(Path(cfg.out) / "demos" / map_name.replace("/", "_")),
        maps=(map_name,),
        experts=cfg.experts,
        games=cfg.demo_games,
        keep_types=cfg.keep_types,
        units="harvesters",
        restrict=cfg.restrict_demos,
        skip_prob=cfg.skip_prob,
        force=cfg.force,
    )


def _bc_config(cfg: ReproduceConfig, map_name: str, masking: bool):
    from beclone.learn.configs import BCConfig

    return BCConfig(
        data=_demo_config(cfg, map_name).out,
        out=str(Path(cfg.out) / "bc" / f"{map_name.replace('/', '_')}-{'mask' if masking else 'nomask'}"),
        epochs=cfg.bc_epochs,
        encoder=cfg.beclone.encoder,
        hidden=cfg.beclone.hidden,
        mask_logits=masking,
        force=cfg.force,
    )


def prepare_bc(cfg: ReproduceConfig, map_name: str, masking: bool) -> str:
    """Demonstrations and the BC checkpoint for a map (reused when made with the same settings)."""
    from beclone.learn import bc, demos

    demos.ensure_dataset(_demo_config(cfg, map_name))
    bc_cfg = _bc_config(cfg, map_name, masking)
    bc.run(bc_cfg)
    return str(Path(bc_cfg.out) / "final.pt")


def _a2c_config(cfg: ReproduceConfig, map_name: str, method: str, masking: bool, seed: int, init: str) -> A2CConfig:
    base = cfg.method_config(method)
    c = replace(
        base,
        map=map_name,
        out=str(Path(cfg.out) / "runs" / run_name(map_name, method, masking, seed, cfg.unit_masks)),
        seed=seed,
        init=init if method in ("bc", "beclone") else "",
        masking=masking,
        unit_masks=cfg.unit_masks,
        eval_seed=base.eval_seed + EVAL_SEED_STRIDE * seed,
        progress=False,
        force=cfg.force,
    )
    if method == "bc":
        c = replace(c, steps=0, value_warmup=0)
    return c


def _job_config(job: dict[str, Any]) -> A2CConfig:
    d = dict(job["config"])
    d["hidden"] = tuple(d["hidden"])
    return A2CConfig(**d)


def run_job(job: dict[str, Any]) -> dict[str, Any]:
    """One run of the grid (a top-level function so that worker processes can run it)."""
    from beclone.learn import a2c

    a2c_cfg = _job_config(job)
    result = a2c.run(a2c_cfg)
    if result.get("label") != job["label"] or result.get("method") != job["method"]:
        result = result | {"label": job["label"], "method": job["method"]}
        write_json(Path(a2c_cfg.out) / "result.json", result)
    return result


def eval_job(job: dict[str, Any]) -> None:
    """A finished run's network in both play modes (greedy and sampled), each kept in its folder."""
    from beclone.learn.a2c import evaluate_mode

    c = _job_config(job)
    for mode in PLAY_MODES:
        evaluate_mode(c.out, c, mode)


def _grid(cfg: ReproduceConfig) -> list[tuple[str, bool, str, int]]:
    return [(m, mk, me, s) for m in cfg.maps for mk in cfg.masking for me in cfg.methods for s in cfg.seeds]


def _jobs(cfg: ReproduceConfig) -> list[dict[str, Any]]:
    jobs = []
    inits: dict[tuple[str, bool], str] = {}
    for m, masking, method, seed in _grid(cfg):
        init = ""
        if method in ("bc", "beclone"):
            if (m, masking) not in inits:
                inits[(m, masking)] = prepare_bc(cfg, m, masking)
            init = inits[(m, masking)]
        c = _a2c_config(cfg, m, method, masking, seed, init)
        jobs.append({"config": asdict(c), "label": _method_label(method, masking, cfg.unit_masks), "method": method})
    return jobs


def _check(cfg: ReproduceConfig) -> None:
    bad = [m for m in cfg.methods if m not in METHODS]
    if bad:
        raise ConfigError(f"reproduce: field 'methods' has {bad}; expected some of {', '.join(METHODS)}")
    if cfg.backend not in BACKENDS:
        raise ConfigError(f"reproduce: field 'backend' is {cfg.backend!r}, expected one of {BACKENDS}")
    if not cfg.maps or not cfg.seeds or not cfg.methods or not cfg.masking:
        raise ConfigError("reproduce: fields 'maps', 'seeds', 'methods' and 'masking' need at least one entry each")
    if cfg.workers < 1:
        raise ConfigError(f"reproduce: field 'workers' is {cfg.workers}, expected at least 1")


REPORT_OUTPUTS = ("table3.csv", "table3.md", "timing.json")


def run(cfg: ReproduceConfig) -> dict[str, Any]:
    """Run (or finish) the grid and write the reports; returns the report paths and timings."""
    _check(cfg)
    t0 = time.perf_counter()
    root, _ = start_run(cfg.out, cfg, list(cfg.seeds), stage="reproduce", outputs=REPORT_OUTPUTS)
    jobs = _jobs(cfg)
    t_prep = time.perf_counter() - t0
    todo = [j for j in jobs if not _finished(j)]
    _map_jobs(cfg, run_job, todo, "reproduce")
    # every run is reported in both play modes; the mode a run was not evaluated in is played once
    _map_jobs(cfg, eval_job, jobs, "evaluate")
    wall = time.perf_counter() - t0
    timing = {"wall_seconds": wall, "prepare_seconds": t_prep, "runs": len(jobs), "ran_now": len(todo)}
    history = (
        read_json(root / "timing.json", "timing").get("invocations", []) if (root / "timing.json").is_file() else []
    )
    history.append(timing)
    write_json(
        root / "timing.json",
        timing | {"invocations": history, "total_wall_seconds": sum(h["wall_seconds"] for h in history)},
    )
    reports = build_reports(cfg.out)
    return {"out": str(root), **reports, **timing}


def _map_jobs(cfg: ReproduceConfig, fn, jobs: list[dict[str, Any]], desc: str) -> None:
    """``fn`` on every job: in this process, in ``workers`` processes or on Ray."""
    if not jobs:
        return
    if cfg.backend == "ray":
        _run_ray(cfg, fn, jobs)
        return
    if cfg.workers <= 1 or len(jobs) <= 1:
        for j in jobs:
            fn(j)
        return
    import multiprocessing as mp

    with ProcessPoolExecutor(max_workers=cfg.workers, mp_context=mp.get_context("spawn")) as pool:
        futures = [pool.submit(fn, j) for j in jobs]
        bar = None
        if cfg.progress:
            from tqdm import tqdm

            bar = tqdm(total=len(futures), unit="run", desc=desc)
        for f in as_completed(futures):
            f.result()
            if bar is not None:
                bar.update(1)
        if bar is not None:
            bar.close()


def _finished(job: dict[str, Any]) -> bool:
    """The run's folder holds a finished run of exactly this job's settings."""
    from beclone.learn.a2c import run_inputs

    folder = Path(job["config"]["out"])
    if not (folder / "result.json").is_file():
        return False
    rec = read_settings(folder)
    c = _job_config(job)
    return rec is not None and rec.get("sha256") == settings_hash(settings_of(c, run_inputs(c)))


def _run_ray(cfg: ReproduceConfig, fn, todo: list[dict[str, Any]]) -> None:
    try:
        import ray
    except ImportError:
        raise ConfigError("reproduce: backend 'ray' needs Ray (pip install 'beclone[ray]')") from None
    ray.init(address=cfg.ray_address or None, ignore_reinit_error=True)
    remote = ray.remote(num_cpus=1)(fn)
    ray.get([remote.remote(j) for j in todo])


# ---------------------------------------------------------------- reports
def read_grid(out: str | os.PathLike) -> ReproduceConfig:
    """The grid a reproduce folder was made with (its ``config.json``), or a RunFolderError."""
    out = Path(out)
    if not out.is_dir():
        raise RunFolderError(f"reproduce folder {out}: no such folder")
    rec = read_settings(out)
    if rec is None or rec["stage"] != "reproduce" or not (out / "config.json").is_file():
        raise RunFolderError(
            f"reproduce folder {out}: holds no reproduce run (expected settings.json of stage 'reproduce' and "
            "config.json, as 'beclone reproduce' writes)"
        )
    d = read_json(out / "config.json", "reproduce config")
    try:
        return config_from_dict(d)
    except (TypeError, ValueError, KeyError) as e:
        raise RunFolderError(f"reproduce config {out / 'config.json'}: not a reproduce grid ({e})") from None


def config_from_dict(d: dict[str, Any]) -> ReproduceConfig:
    """A :class:`ReproduceConfig` from its JSON form (lists back to tuples)."""

    def conv(cls, data: dict[str, Any]):
        known = {f.name: f for f in fields(cls)}
        unknown = sorted(set(data) - set(known))
        if unknown:
            raise ValueError(f"unknown field {unknown[0]!r}")
        out = {}
        for k, v in data.items():
            if k in ("ha", "beclone") and cls is ReproduceConfig:
                out[k] = conv(A2CConfig, v)
            elif isinstance(v, list):
                out[k] = tuple(v)
            else:
                out[k] = v
        return cls(**out)

    return conv(ReproduceConfig, d)


def _results(out: Path, cfg: ReproduceConfig) -> tuple[list[dict[str, Any]], list[str], list[str]]:
    """The grid's finished runs whose folders hold its settings; the missing and the stale folders."""
    from beclone.learn.a2c import evaluate_mode, read_result, run_inputs

    rows, missing, stale = [], [], []
    bc_final: dict[tuple[str, bool], str] = {}
    for m, masking, method, seed in _grid(cfg):
        init = ""
        if method in ("bc", "beclone"):
            init = bc_final.setdefault((m, masking), str(Path(_bc_config(cfg, m, masking).out) / "final.pt"))
        c = _a2c_config(cfg, m, method, masking, seed, init)
        folder = Path(c.out)
        res = folder / "result.json"
        if not res.is_file():
            missing.append(folder.name)
            continue
        rec = read_settings(folder)
        try:
            want = settings_hash(settings_of(c, run_inputs(c)))
        except BecloneError:  # the BC checkpoint it started from is gone
            want = None
        if rec is None or rec.get("sha256") != want:
            stale.append(folder.name)
            continue
        r = read_result(res)
        r["folder"] = str(folder)
        r["method"] = method
        r["label"] = _method_label(method, masking, cfg.unit_masks)
        r["config"] = read_json(folder / "config.json", "run config")
        r["evals"] = {mode: evaluate_mode(folder, c, mode, compute=False) for mode in PLAY_MODES}
        rows.append(r)
    return rows, missing, stale


def _label(r: dict[str, Any]) -> str:
    return r.get("label") or _method_label(r["method"], bool(r.get("masking")), bool(r.get("unit_masks")))


def _mean_std(values: list[float | None]) -> tuple[float | None, float | None, int]:
    vals = [v for v in values if v is not None]
    if not vals:
        return None, None, 0
    m = sum(vals) / len(vals)
    sd = math.sqrt(sum((v - m) ** 2 for v in vals) / (len(vals) - 1)) if len(vals) > 1 else 0.0
    return m, sd, len(vals)


def _cell(values: list[float | None]) -> str:
    m, sd, n = _mean_std(values)
    if m is None:
        return "-"
    return f"{m:.2f} ± {sd:.2f}" if n > 1 else f"{m:.2f}"


def _first_cell(evals: list[dict[str, Any]], key: str, count_key: str) -> str:
    """Mean ± sd over seeds of the per-seed means over the episodes that had the event, with their count."""
    hit = sum(int(e.get(count_key) or 0) for e in evals)
    total = sum(int(e.get("episodes") or 0) for e in evals)
    return f"{_cell([e.get(key) for e in evals])} ({hit}/{total})"


METHOD_NAMES = {"ha": "HA", "bc": "BC only", "beclone": "BeClone"}


def _expert_name(spec: str) -> str:
    return spec.rsplit(":", 1)[-1]


def _settings_line(label: str, rs: list[dict[str, Any]]) -> str:
    keys = (
        ("steps", "steps"),
        ("lr", "lr"),
        ("entropy_coef", "entropy"),
        ("value_coef", "value weight"),
        ("value_warmup", "critic-only steps"),
        ("gamma", "gamma"),
        ("max_grad_norm", "grad clip"),
        ("num_envs", "envs"),
        ("n_steps", "n_steps"),
        ("reward", "reward"),
        ("hidden", "hidden"),
        ("masking", "masking"),
        ("unit_masks", "unit masks"),
        ("eval_episodes", "eval episodes"),
    )
    if all(r["method"] == "bc" for r in rs):
        # no A2C step is taken: only the network and the evaluation settings apply
        keys = tuple(kv for kv in keys if kv[0] in ("steps", "hidden", "masking", "unit_masks", "eval_episodes"))
    parts = []
    for k, name in keys:
        vals = sorted({str(r["config"].get(k)) for r in rs})
        parts.append(f"{name} {'/'.join(vals)}")
    seeds = sorted((r["seed"], r["config"].get("eval_seed")) for r in rs)
    eps = rs[0]["config"].get("eval_episodes")
    ev = ", ".join(f"s{s}: {e}..{e + eps - 1}" for s, e in seeds)
    return f"- {label}: " + ", ".join(parts) + f"; evaluation seeds {ev}."


def build_reports(out: str | os.PathLike, maps: tuple[str, ...] | None = None) -> dict[str, Any]:
    """Rebuild table3.csv, table3.md and the curves from the run folders of the grid in ``out``.

    The grid is the folder's own ``config.json``; only runs whose folders hold its settings
    are counted (the others are listed as missing or stale). ``maps`` narrows the maps.
    """
    out = Path(out)
    cfg = read_grid(out)
    if maps:
        unknown = [m for m in maps if m not in cfg.maps]
        if unknown:
            raise RunFolderError(f"reproduce folder {out}: was made for maps {list(cfg.maps)}, not {unknown}")
        cfg = replace(cfg, maps=tuple(maps))
    results, missing, stale = _results(out, cfg)
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(CSV_FIELDS)
    for r in results:
        for mode, e in r["evals"].items():
            if e is None:
                continue
            w.writerow(
                [r["map"], _label(r), r["seed"], mode, r["steps"], e.get("episodes")]
                + [
                    "" if e.get(k) is None else (f"{e[k]:.4g}" if isinstance(e[k], float) else e[k])
                    for k in (
                        "t_first_harvest",
                        "harvest_episodes",
                        "t_first_return",
                        "return_episodes",
                        "r",
                        "returned",
                    )
                ]
            )
    write_atomic(out / "table3.csv", buf.getvalue())
    maps = cfg.maps
    experts = ", ".join(_expert_name(e) for e in cfg.experts)
    lines = [
        "# Table 3: HA (A2C from scratch), BC alone, and BeClone (A2C from behaviour cloning)",
        "",
        "Per map: the ceiling (the most two workers can do in 2000 cycles), the demonstrations' experts against "
        "Idle, the paper's numbers, and ours (mean ± sd over training seeds; each seed is evaluated on its own "
        "fixed-seed episodes). t_first_* are cycles, the mean over the episodes that had the event, with "
        "(episodes that had it / episodes) ('-' = none had it); r is the resource_gather reward per 2000-cycle "
        "episode (+1 per harvest, +1 per return); returned is resources returned per episode; "
        "% ceiling = returned / ceiling. A BC only row is the map's one BC network (where every BeClone run "
        "starts) evaluated on each training seed's episodes. Every network is evaluated twice on the same "
        "episodes: play greedy takes its likeliest actions, play sampled draws them from it. "
        "The settings of every row follow the table.",
        "",
        "| map | method | play | seeds | steps | t_first_harvest | t_first_return | r | returned | % ceiling |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    expert_games = 3
    for m in maps:
        c = ceiling(m)
        lines.append(
            f"| {m} | **ceiling** ({'exact' if c.exact else 'bound'}) | | | | | | {c.bound_r} | {c.bound_returned} | 100% |"
        )
        scores = expert_scores(m, tuple(cfg.experts), episodes=expert_games)
        for bot, s in scores.items():
            pct = 100 * s["returned"] / c.bound_returned if c.bound_returned else 0
            lines.append(
                f"| {m} | expert {_expert_name(bot)} | | | | {fmt(s['t_first_harvest'])} | {fmt(s['t_first_return'])} | "
                f"{s['r']:.2f} | {s['returned']:.2f} | {pct:.0f}% |"
            )
        for method, (fh, fr, rr) in PAPER_TABLE3.get(m, {}).items():
            lines.append(
                f"| {m} | paper {method.upper() if method == 'ha' else 'BeClone'} | | 3 | 2M | {fmt(fh)} | {fmt(fr)} | {rr} | | |"
            )
        for method in METHODS:
            for lab in sorted({_label(r) for r in results if r["map"] == m and r["method"] == method}):
                rs = [r for r in results if r["map"] == m and _label(r) == lab]
                steps = sorted({r["steps"] for r in rs})
                for mode in PLAY_MODES:
                    ev = [r["evals"][mode] for r in rs if r["evals"].get(mode) is not None]
                    if not ev:
                        lines.append(
                            f"| {m} | ours {METHOD_NAMES[method]} ({lab}) | {mode} | 0 of {len(rs)} | | "
                            "not evaluated: rerun `beclone reproduce` with the same settings | | | | |"
                        )
                        continue
                    ret_mean = _mean_std([e["returned"] for e in ev])[0] or 0.0
                    pct = 100 * ret_mean / c.bound_returned if c.bound_returned else 0
                    seeds = f"{len(ev)}" if len(ev) == len(rs) else f"{len(ev)} of {len(rs)}"
                    lines.append(
                        f"| {m} | ours {METHOD_NAMES[method]} ({lab}) | {mode} | {seeds} | "
                        f"{'/'.join(_steps(s) for s in steps)} | "
                        f"{_first_cell(ev, 't_first_harvest', 'harvest_episodes')} | "
                        f"{_first_cell(ev, 't_first_return', 'return_episodes')} | "
                        f"{_cell([e['r'] for e in ev])} | {_cell([e['returned'] for e in ev])} | {pct:.0f}% |"
                    )
    lines.append("")
    for mode in PLAY_MODES:
        evs = [r["evals"][mode] for r in results if r["evals"].get(mode) is not None]
        distinct = [e["distinct_episodes"] for e in evs if "distinct_episodes" in e]
        if distinct:
            lines.append(
                f"Distinct evaluation episodes per run (a seed is not a game), {mode} play: {min(distinct)} to "
                f"{max(distinct)} of {'/'.join(sorted({str(e.get('episodes')) for e in evs}))}."
            )
    sps = [r["steps_per_second"] for r in results if r.get("steps_per_second")]
    timing = read_json(out / "timing.json", "timing") if (out / "timing.json").is_file() else {}
    lines += [
        "",
        f"Experts: {experts}, each scored over {expert_games} games against Idle (game seeds 0..{expert_games - 1}; "
        "a deterministic bot plays the same game whatever the seed).",
        f"Demonstrations: {experts} against Idle, {cfg.demo_games} games per expert and map, action types "
        f"{', '.join(cfg.keep_types)} of the harvesting workers, restricted {'on' if cfg.restrict_demos else 'off'}, "
        f"commands withheld with probability {cfg.skip_prob:g}. BC: {cfg.bc_epochs} epochs at most.",
        "",
        "Settings of the rows (from each run folder's config.json):",
        "",
    ]
    for m in maps:
        for method in METHODS:
            for lab in sorted({_label(r) for r in results if r["map"] == m and r["method"] == method}):
                rs = [r for r in results if r["map"] == m and _label(r) == lab]
                lines.append(_settings_line(f"{m} {lab}", rs))
    lines += [
        "",
        f"Runs: {len(results)} of the grid's {len(_grid(cfg))}"
        + (f"; not finished: {', '.join(missing)}" if missing else "")
        + (f"; left out, made with other settings: {', '.join(stale)}" if stale else "")
        + f". Mean env steps/s per A2C run, learning included: {(sum(sps) / len(sps)) if sps else 0:.0f}. "
        f"Wall time over all invocations: {timing.get('total_wall_seconds', 0) / 60:.1f} min "
        f"(last: {timing.get('wall_seconds', 0) / 60:.1f} min).",
    ]
    write_atomic(out / "table3.md", "\n".join(lines) + "\n")
    curves = _plot_curves(out, results, maps)
    return {
        "table_md": str(out / "table3.md"),
        "table_csv": str(out / "table3.csv"),
        "curves": curves,
        "results": len(results),
        "missing": missing,
        "stale": stale,
    }


def _steps(s: int) -> str:
    if s >= 1_000_000 and s % 100_000 == 0:
        return f"{s / 1e6:g}M"
    if s >= 1000 and s % 1000 == 0:
        return f"{s // 1000}k"
    return str(s)


def _plot_curves(out: Path, results: list[dict], maps: tuple[str, ...]) -> list[str]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    paths = []
    for m in maps:
        rs = [r for r in results if r["map"] == m]
        if not rs:
            continue
        fig, ax = plt.subplots(figsize=(6, 4))
        for lab in sorted({_label(r) for r in rs}):
            series: dict[int, list[float]] = {}
            for r in rs:
                if _label(r) != lab:
                    continue
                mpath = Path(r["folder"]) / "metrics.csv"
                if not mpath.is_file():
                    continue
                rows, torn = read_metrics(mpath)
                if torn:
                    print(f"{mpath}: {torn}", file=sys.stderr)
                for row in rows:
                    if row.get("r"):
                        series.setdefault(int(float(row["step"])), []).append(float(row["r"]))
            if series:
                xs = sorted(series)
                ax.plot(xs, [sum(series[x]) / len(series[x]) for x in xs], label=lab)
        c = ceiling(m)
        ax.axhline(c.bound_r, color="gray", linestyle="--", label="ceiling")
        ax.set_xlabel("timesteps")
        ax.set_ylabel("r per episode (training)")
        ax.set_title(f"{m}: reward against timesteps")
        ax.legend()
        fig.tight_layout()
        p = out / f"curve-{m.replace('/', '_')}.png"
        with atomic_file(p) as f:
            fig.savefig(f, dpi=100, format="png")
        plt.close(fig)
        paths.append(str(p))
    return paths

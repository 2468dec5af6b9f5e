"""The paper's Table 3: HA (A2C from scratch) and BeClone (A2C from BC) on the three harvest maps.

:func:`run` does, in ``out``:

1. per map: demonstrations of the experts against Idle (``demos/<map>``), then
   behaviour cloning (``bc/<map>-<masking>/final.pt``); both are kept and reused;
2. the grid of A2C runs, one folder per run ``runs/<map>-<method>-s<seed>``
   (``method`` is ``ha`` or ``beclone``, with ``+mask`` for the masked variant),
   spread over ``workers`` processes (``backend="local"``) or a Ray cluster
   (``backend="ray"``). A run with a ``result.json`` is finished and skipped; an
   interrupted one resumes from its ``checkpoints/last.pt``;
3. the reports, rebuilt from the run folders alone (:func:`build_reports`):
   ``table3.csv`` (one row per run: ``map,method,seed,steps,t_first_harvest,
   t_first_return,r,returned``, empty where never), ``table3.md`` (mean ± standard
   deviation over seeds, the paper's numbers, the ceiling and the experts side by
   side) and ``curve-<map>.png`` (training r against timesteps, one line per method,
   mean over seeds).
"""

from __future__ import annotations

import csv
import io
import math
import os
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any

from beclone.learn.common import ConfigError, atomic_write_text, read_json, start_run, write_json
from beclone.learn.evaluate import PAPER_TABLE3, ceiling, expert_scores, fmt

CSV_FIELDS = ("map", "method", "seed", "steps", "t_first_harvest", "t_first_return", "r", "returned")
BACKENDS = ("local", "ray")


@dataclass(frozen=True)
class ReproduceConfig:
    """The experiment grid (``beclone reproduce --help`` shows the same fields)."""

    maps: tuple[str, ...] = ("4x4", "6x6", "8x8")
    seeds: tuple[int, ...] = (1, 2, 3)
    steps: int = 2_000_000
    methods: tuple[str, ...] = ("ha", "beclone")
    #: Masking variants to run: False = the paper's unmasked training, True = masked.
    masking: tuple[bool, ...] = (False,)
    out: str = "runs/reproduce"
    workers: int = 2
    backend: str = "local"
    #: Ray cluster address for backend ray (empty: start or join a local one).
    ray_address: str = ""
    #: Demonstrations: experts, games per expert, kept action types, harvesters only.
    experts: tuple[str, ...] = ("WorkerRush", "WorkerDefense")
    demo_games: int = 100
    keep_types: tuple[str, ...] = ("move", "harvest", "return")
    #: Experts play only the commands the learner can give (see DemoConfig.restrict).
    restrict_demos: bool = True
    #: Withhold each expert command with this probability while recording (DemoConfig.skip_prob).
    skip_prob: float = 0.0
    #: Unit-level masks in A2C and evaluation (see unitmask.py); labelled ``+unit``.
    unit_masks: bool = False
    bc_epochs: int = 30
    #: A2C settings shared by every run (the rest are A2CConfig's defaults).
    num_envs: int = 8
    n_steps: int = 5
    lr: float = 7e-4
    #: The entropy weight (the paper's eta).
    entropy_coef: float = 0.1
    #: The value-loss weight (the paper's beta).
    value_coef: float = 0.25
    gamma: float = 0.99
    max_grad_norm: float = 0.5
    #: First steps of a run train only the critic (the BC policy is left as it is).
    value_warmup: int = 0
    reward: str = "paper"
    hidden: tuple[int, ...] = (256, 256)
    eval_episodes: int = 8
    log_every: int = 20_000
    checkpoint_every: int = 100_000
    progress: bool = False
    extra: dict[str, Any] = field(default_factory=dict)


CEILING_HARVESTER = "beclone.learn.evaluate:CeilingHarvester"
#: Named settings of the grid (the module docstring's table); ``paper`` is the defaults.
RECIPES: dict[str, dict[str, Any]] = {
    "paper": {},
    "plus": {
        "experts": (CEILING_HARVESTER,),
        "skip_prob": 0.3,
        "demo_games": 20,
        "masking": (True,),
        "unit_masks": True,
        "lr": 1e-5,
        "entropy_coef": 0.01,
        "value_warmup": 8000,
    },
}


def recipe_config(recipe: str = "paper", **overrides: Any) -> ReproduceConfig:
    """A :class:`ReproduceConfig` with a recipe's settings; ``overrides`` win over the recipe."""
    if recipe not in RECIPES:
        raise ConfigError(f"reproduce: field 'recipe' is {recipe!r}, expected one of {sorted(RECIPES)}")
    return ReproduceConfig(**(RECIPES[recipe] | overrides))


def _method_label(method: str, masking: bool, unit_masks: bool = False) -> str:
    return method + ("+mask" if masking else "") + ("+unit" if unit_masks else "")


def run_name(map_name: str, method: str, masking: bool, seed: int, unit_masks: bool = False) -> str:
    return f"{map_name.replace('/', '_')}-{_method_label(method, masking, unit_masks)}-s{seed}"


def prepare_bc(cfg: ReproduceConfig, map_name: str, masking: bool) -> str:
    """Demonstrations and the BC checkpoint for a map (reused when already there)."""
    from beclone.learn import bc, demos

    root = Path(cfg.out)
    data = root / "demos" / map_name.replace("/", "_")
    if not (data / "manifest.json").is_file():
        demos.record(
            demos.DemoConfig(
                out=str(data),
                maps=(map_name,),
                experts=cfg.experts,
                games=cfg.demo_games,
                keep_types=cfg.keep_types,
                units="harvesters",
                restrict=cfg.restrict_demos,
                skip_prob=cfg.skip_prob,
                force=True,
            )
        )
    bc_out = root / "bc" / f"{map_name.replace('/', '_')}-{'mask' if masking else 'nomask'}"
    final = bc_out / "final.pt"
    if not final.is_file():
        bc.run(
            bc.BCConfig(data=str(data), out=str(bc_out), epochs=cfg.bc_epochs, hidden=cfg.hidden, mask_logits=masking)
        )
    return str(final)


def _a2c_config(cfg: ReproduceConfig, map_name: str, method: str, masking: bool, seed: int, init: str):
    from beclone.learn.a2c import A2CConfig

    base = A2CConfig(
        map=map_name,
        out=str(Path(cfg.out) / "runs" / run_name(map_name, method, masking, seed, cfg.unit_masks)),
        steps=cfg.steps,
        num_envs=cfg.num_envs,
        n_steps=cfg.n_steps,
        lr=cfg.lr,
        entropy_coef=cfg.entropy_coef,
        value_coef=cfg.value_coef,
        gamma=cfg.gamma,
        max_grad_norm=cfg.max_grad_norm,
        value_warmup=cfg.value_warmup,
        seed=seed,
        init=init if method == "beclone" else "",
        masking=masking,
        unit_masks=cfg.unit_masks,
        reward=cfg.reward,
        hidden=cfg.hidden,
        eval_episodes=cfg.eval_episodes,
        log_every=cfg.log_every,
        checkpoint_every=cfg.checkpoint_every,
    )
    return replace(base, **cfg.extra) if cfg.extra else base


def run_job(job: dict[str, Any]) -> dict[str, Any]:
    """One A2C run of the grid (a top-level function so that worker processes can run it)."""
    from beclone.learn import a2c

    a2c_cfg = a2c.A2CConfig(**job["config"])
    done = Path(a2c_cfg.out) / "result.json"
    if done.is_file():
        return read_json(done, "run result")
    result = a2c.run(a2c_cfg)
    result["label"] = job["label"]
    write_json(done, result)
    return result


def _jobs(cfg: ReproduceConfig) -> list[dict[str, Any]]:
    jobs = []
    for m in cfg.maps:
        for masking in cfg.masking:
            init = prepare_bc(cfg, m, masking) if "beclone" in cfg.methods else ""
            for method in cfg.methods:
                for seed in cfg.seeds:
                    c = _a2c_config(cfg, m, method, masking, seed, init)
                    d = asdict(c)
                    d["hidden"] = tuple(d["hidden"])
                    jobs.append({"config": d, "label": _method_label(method, masking, cfg.unit_masks)})
    return jobs


def run(cfg: ReproduceConfig) -> dict[str, Any]:
    """Run (or finish) the grid and write the reports; returns the report paths and timings."""
    bad = [m for m in cfg.methods if m not in ("ha", "beclone")]
    if bad:
        raise ConfigError(f"reproduce: field 'methods' has {bad}; expected ha and/or beclone")
    if cfg.backend not in BACKENDS:
        raise ConfigError(f"reproduce: field 'backend' is {cfg.backend!r}, expected one of {BACKENDS}")
    t0 = time.perf_counter()
    root = start_run(cfg.out, cfg, list(cfg.seeds))
    jobs = _jobs(cfg)
    t_prep = time.perf_counter() - t0
    todo = [j for j in jobs if not (Path(j["config"]["out"]) / "result.json").is_file()]
    if cfg.backend == "ray":
        _run_ray(cfg, todo)
    elif cfg.workers <= 1 or len(todo) <= 1:
        for j in todo:
            run_job(j)
    else:
        import multiprocessing as mp

        with ProcessPoolExecutor(max_workers=cfg.workers, mp_context=mp.get_context("spawn")) as pool:
            futures = [pool.submit(run_job, j) for j in todo]
            bar = None
            if cfg.progress:
                from tqdm import tqdm

                bar = tqdm(total=len(futures), unit="run", desc="reproduce")
            for f in as_completed(futures):
                f.result()
                if bar is not None:
                    bar.update(1)
            if bar is not None:
                bar.close()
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
    reports = build_reports(cfg.out, cfg.maps)
    return {"out": str(root), **reports, **timing}


def _run_ray(cfg: ReproduceConfig, todo: list[dict[str, Any]]) -> None:
    try:
        import ray
    except ImportError:
        raise ConfigError("reproduce: backend 'ray' needs Ray (pip install 'beclone[ray]')") from None
    ray.init(address=cfg.ray_address or None, ignore_reinit_error=True)
    remote = ray.remote(num_cpus=1)(run_job)
    ray.get([remote.remote(j) for j in todo])


# ---------------------------------------------------------------- reports
def _results(out: Path) -> list[dict[str, Any]]:
    rows = []
    for res in sorted((out / "runs").glob("*/result.json")):
        r = read_json(res, "run result")
        r["folder"] = str(res.parent)
        rows.append(r)
    return rows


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


def build_reports(
    out: str | os.PathLike, maps: tuple[str, ...] | None = None, expert_bots=("WorkerRush", "WorkerDefense")
) -> dict[str, str]:
    """Rebuild table3.csv, table3.md and the curves from the run folders under ``out/runs``."""
    out = Path(out)
    results = _results(out)
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(CSV_FIELDS)
    for r in results:
        e = r["eval"]
        w.writerow(
            [r["map"], _label(r), r["seed"], r["steps"]]
            + [
                "" if e.get(k) is None else f"{e[k]:.4g}"
                for k in ("t_first_harvest", "t_first_return", "r", "returned")
            ]
        )
    atomic_write_text(out / "table3.csv", buf.getvalue())
    maps = tuple(maps) if maps else tuple(dict.fromkeys(r["map"] for r in results))
    lines = [
        "# Table 3: HA (A2C from scratch) vs BeClone (A2C from behaviour cloning)",
        "",
        "Per map: the ceiling (the most two workers can do in 2000 cycles), the experts against Idle, "
        "the paper's numbers, and ours (mean ± sd over seeds, evaluated on fixed-seed episodes). "
        "t_first_* are cycles ('-' = never); r is the resource_gather reward per 2000-cycle episode "
        "(+1 per harvest, +1 per return); returned is resources returned per episode; "
        "% ceiling = returned / ceiling.",
        "",
        "| map | method | seeds | steps | t_first_harvest | t_first_return | r | returned | % ceiling |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for m in maps:
        c = ceiling(m)
        lines.append(
            f"| {m} | **ceiling** ({'exact' if c.exact else 'bound'}) | | | | | {c.bound_r} | {c.bound_returned} | 100% |"
        )
        try:
            experts = expert_scores(m, tuple(expert_bots), episodes=3)
        except Exception as e:  # an expert missing from the registry should not cost the table
            experts = {}
            lines.append(f"| {m} | experts unavailable ({type(e).__name__}) | | | | | | | |")
        for bot, s in experts.items():
            pct = 100 * s["returned"] / c.bound_returned if c.bound_returned else 0
            lines.append(
                f"| {m} | expert {bot} | | | {fmt(s['t_first_harvest'])} | {fmt(s['t_first_return'])} | "
                f"{s['r']:.2f} | {s['returned']:.2f} | {pct:.0f}% |"
            )
        for method, (fh, fr, rr) in PAPER_TABLE3.get(m, {}).items():
            lines.append(
                f"| {m} | paper {method.upper() if method == 'ha' else 'BeClone'} | 3 | 2M | {fmt(fh)} | {fmt(fr)} | {rr} | | |"
            )
        labels = sorted({_label(r) for r in results if r["map"] == m})
        for lab in labels:
            rs = [r for r in results if r["map"] == m and _label(r) == lab]
            ev = [r["eval"] for r in rs]
            ret_mean = _mean_std([e["returned"] for e in ev])[0] or 0.0
            pct = 100 * ret_mean / c.bound_returned if c.bound_returned else 0
            steps = sorted({r["steps"] for r in rs})
            lines.append(
                f"| {m} | ours {lab} | {len(rs)} | {'/'.join(_steps(s) for s in steps)} | "
                f"{_cell([e.get('t_first_harvest') for e in ev])} | {_cell([e.get('t_first_return') for e in ev])} | "
                f"{_cell([e['r'] for e in ev])} | {_cell([e['returned'] for e in ev])} | {pct:.0f}% |"
            )
    distinct = [r["eval"]["distinct_episodes"] for r in results if "distinct_episodes" in r["eval"]]
    if distinct:
        lines += [
            "",
            f"Distinct evaluation episodes per run (a seed is not a game): {min(distinct)} to {max(distinct)} "
            f"of {'/'.join(sorted({str(r['eval'].get('episodes')) for r in results}))}, "
            f"{'/'.join(sorted({'greedy' if r['eval'].get('greedy') else 'sampled' for r in results}))} play.",
        ]
    sps = [r["steps_per_second"] for r in results if r.get("steps_per_second")]
    timing = read_json(out / "timing.json", "timing") if (out / "timing.json").is_file() else {}
    lines += [
        "",
        f"Runs: {len(results)}. Mean env steps/s per run, learning included: "
        f"{(sum(sps) / len(sps)) if sps else 0:.0f}. Wall time over all invocations: "
        f"{timing.get('total_wall_seconds', 0) / 60:.1f} min (last: {timing.get('wall_seconds', 0) / 60:.1f} min).",
    ]
    atomic_write_text(out / "table3.md", "\n".join(lines) + "\n")
    curves = _plot_curves(out, results, maps)
    return {"table_md": str(out / "table3.md"), "table_csv": str(out / "table3.csv"), "curves": curves}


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
                with open(mpath, newline="", encoding="utf-8") as f:
                    for row in csv.DictReader(f):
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
        tmp = p.with_name(f".{p.name}.tmp.png")
        fig.savefig(tmp, dpi=100)
        plt.close(fig)
        os.replace(tmp, p)
        paths.append(str(p))
    return paths

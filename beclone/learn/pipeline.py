"""The whole BeClone pipeline on one map with built-in defaults: demos, BC, A2C, evaluation, report.

``beclone pipeline`` writes, in ``out`` (default ``runs/pipeline``):

==================  ===========================================================
 path                content
==================  ===========================================================
 ``demos/``          WorkerRush and WorkerDefense against Idle, the harvesting
                     workers' moves, harvests and returns (the paper's data)
 ``bc/``             behaviour cloning run (``bc/final.pt``)
 ``beclone/``        A2C from the BC weights (``beclone/final.pt``)
 ``ha/``             A2C from scratch with the same budget (unless ``baseline``
                     is off)
 ``report.md``       the paper's metrics of every stage next to the ceiling, the
                     experts and the paper's Table 3 row for the map
 ``report.json``     the same figures as data
==================  ===========================================================

Every stage records the settings that determine its output (``settings.json``): run
again with the same settings, the finished stages are reused and an interrupted one
resumes; with other settings the command refuses, naming the setting that differs,
unless ``force`` asks to redo the stages whose settings changed.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from beclone.fsutil import write_atomic
from beclone.learn.common import start_run, write_json
from beclone.learn.evaluate import PAPER_TABLE3, ceiling, expert_scores, fmt


@dataclass(frozen=True)
class PipelineConfig:
    """Pipeline settings (``beclone pipeline --help`` shows the same fields)."""

    #: Map: 4x4, 6x6, 8x8 or a map file.
    map: str = "4x4"
    #: Output folder.
    out: str = "runs/pipeline"
    #: Demonstration experts.
    experts: tuple[str, ...] = ("WorkerRush", "WorkerDefense")
    #: Demonstration games per expert.
    demo_games: int = 100
    #: Experts play only the commands the learner can give (see DemoConfig.restrict).
    restrict_demos: bool = True
    #: BC epochs.
    bc_epochs: int = 30
    #: A2C env steps of each trained method.
    steps: int = 150_000
    #: Masked A2C (the paper's is unmasked; masks reach the ceiling far sooner).
    masking: bool = True
    #: Reward preset: paper, completed or shaped.
    reward: str = "paper"
    #: Also train the from-scratch baseline (HA) with the same budget.
    baseline: bool = True
    #: Seed.
    seed: int = 1
    #: Parallel games.
    num_envs: int = 8
    #: Hidden layer widths.
    hidden: tuple[int, ...] = (256, 256)
    #: Evaluation episodes.
    eval_episodes: int = 8
    #: Steps between metric rows.
    log_every: int = 20_000
    #: Show progress bars.
    progress: bool = False
    #: Redo the stages whose folders hold the output of other settings (their outputs are replaced).
    force: bool = False


def run(cfg: PipelineConfig) -> dict[str, Any]:
    """Run every stage (reusing finished ones of the same settings) and write the report; returns its figures."""
    from dataclasses import replace

    from beclone.learn import a2c, bc, demos
    from beclone.learn.checkpoint import load_model

    t0 = time.perf_counter()
    root, _ = start_run(cfg.out, cfg, [cfg.seed], stage="pipeline", outputs=("report.md", "report.json"))
    timings: dict[str, float] = {}
    data = root / "demos"
    t = time.perf_counter()
    demos.ensure_dataset(
        demos.DemoConfig(
            out=str(data),
            maps=(cfg.map,),
            experts=cfg.experts,
            games=cfg.demo_games,
            keep_types=("move", "harvest", "return"),
            units="harvesters",
            restrict=cfg.restrict_demos,
            force=cfg.force,
        ),
        progress=cfg.progress,
    )
    timings["demos_s"] = time.perf_counter() - t
    manifest = demos.read_manifest(data)
    t = time.perf_counter()
    bc_final = root / "bc" / "final.pt"
    bc_summary = bc.run(
        bc.BCConfig(
            data=str(data),
            out=str(root / "bc"),
            epochs=cfg.bc_epochs,
            hidden=cfg.hidden,
            mask_logits=cfg.masking,
            seed=cfg.seed,
            progress=cfg.progress,
            force=cfg.force,
        )
    )
    timings["bc_s"] = time.perf_counter() - t
    base = a2c.A2CConfig(
        map=cfg.map,
        steps=cfg.steps,
        masking=cfg.masking,
        reward=cfg.reward,
        seed=cfg.seed,
        num_envs=cfg.num_envs,
        hidden=cfg.hidden,
        eval_episodes=cfg.eval_episodes,
        log_every=cfg.log_every,
        progress=cfg.progress,
        force=cfg.force,
    )
    t = time.perf_counter()
    bc_model, _ = load_model(bc_final)
    bc_eval = a2c.evaluate_model(bc_model, base)
    timings["bc_eval_s"] = time.perf_counter() - t
    results: dict[str, Any] = {}
    methods = [("beclone", str(bc_final))] + ([("ha", "")] if cfg.baseline else [])
    for name, init in methods:
        t = time.perf_counter()
        results[name] = a2c.run(replace(base, out=str(root / name), init=init))
        timings[f"{name}_s"] = time.perf_counter() - t
    c = ceiling(cfg.map)
    experts = expert_scores(cfg.map, cfg.experts, episodes=3)
    timings["total_s"] = time.perf_counter() - t0
    report = {
        "map": cfg.map,
        "ceiling": c.to_dict(),
        "experts": experts,
        "demos": {"samples": manifest["samples"], "by_type": manifest["samples_by_action_type"]},
        "bc": {"best": bc_summary.get("best"), "eval": bc_eval},
        "a2c": {
            k: v["eval"] | {"steps": v["steps"], "steps_per_second": v.get("steps_per_second")}
            for k, v in results.items()
        },
        "paper": PAPER_TABLE3.get(cfg.map, {}),
        "timings": timings,
    }
    write_json(root / "report.json", report)
    write_atomic(root / "report.md", _markdown(cfg, report))
    return report


def _first(e: dict[str, Any], key: str, count: str) -> str:
    """A mean over the episodes that had the event, with how many did."""
    n = e.get("episodes")
    return fmt(e.get(key)) + (f" ({e[count]}/{n})" if count in e and n else "")


def _row(name: str, e: dict[str, Any], ceil: int) -> str:
    pct = 100 * e["returned"] / ceil if ceil else 0.0
    return (
        f"| {name} | {_first(e, 't_first_harvest', 'harvest_episodes')} | "
        f"{_first(e, 't_first_return', 'return_episodes')} | {e['r']:.2f} | {e['returned']:.2f} | {pct:.0f}% |"
    )


def _markdown(cfg: PipelineConfig, rep: dict[str, Any]) -> str:
    c = rep["ceiling"]
    lines = [
        f"# BeClone pipeline on {cfg.map}",
        "",
        f"Demonstrations: {rep['demos']['samples']} samples ({rep['demos']['by_type']}) from "
        f"{', '.join(cfg.experts)} against Idle, {cfg.demo_games} games each. "
        f"A2C: {'/'.join(str(s) for s in sorted({e['steps'] for e in rep['a2c'].values()})) or 0} steps per method, masking {'on' if cfg.masking else 'off'}, reward '{cfg.reward}'. "
        f"Evaluation: {cfg.eval_episodes} episodes of 2000 cycles with fixed seeds; t_first_* are means over "
        "the episodes that had the event (how many did / episodes).",
        "",
        "| policy | t_first_harvest | t_first_return | r | returned | % ceiling |",
        "|---|---|---|---|---|---|",
        f"| ceiling ({'exact' if c['exact'] else 'upper bound'}) | | | {c['bound_r']} | {c['bound_returned']} | 100% |",
    ]
    for bot, s in rep["experts"].items():
        lines.append(_row(f"expert {bot}", s, c["bound_returned"]))
    lines.append(_row("BC only", rep["bc"]["eval"], c["bound_returned"]))
    for name, e in rep["a2c"].items():
        lines.append(
            _row("BeClone (BC + A2C)" if name == "beclone" else "HA (A2C from scratch)", e, c["bound_returned"])
        )
    for method, (fh, fr, rr) in rep["paper"].items():
        lines.append(f"| paper {'BeClone' if method == 'beclone' else 'HA'} | {fmt(fh)} | {fmt(fr)} | {rr} | | |")
    t = rep["timings"]
    lines += ["", "Wall time: " + ", ".join(f"{k[:-2]} {v:.0f} s" for k, v in t.items()) + "."]
    return "\n".join(lines) + "\n"


def report_path(out: str) -> Path:
    return Path(out) / "report.md"

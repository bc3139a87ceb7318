"""The stability map (python -m mpe stability): scenes where methods fail,
each run with variants of the method until its end or its failure, as a
sweep (mpe.sweep: one Dask task a run, resumable), and docs/stability.md
written from the results: for every cell, survived or failed, the cause and
time of a failure, and the stability monitor's worst figures over the run
(diagnostics.csv holds the worst of every step since its row before, so its
rows together hold the run's worst).
"""
from __future__ import annotations

import csv
import datetime
import json
import math
import subprocess
import traceback
from pathlib import Path

from . import sweep as _sweep

G, LEE_H = 9.81, 0.04
_C0 = math.sqrt(G * LEE_H)


# Lee's flume cut to 2 m, the bump starting at 0.3 m: room for 1 s at Fr 1.5.
_SHORT_FLUME = ["scene.tank.length=2.0", "body.0.x_center=0.3", "gauge=[]"]


def _lee(fr, end=1.0):
    return ("cases/lee_fr101_coarse.toml", _SHORT_FLUME + [f"body.0.motion.speed={fr * _C0!r}", f"time.end={end}"])


# name: (case file under the source tree, overrides), what it tests.
SCENES = {
    "dam_break": (("cases/dam_break.toml", []), "a dam break onto a wall: impact, jet, overturning"),
    "block_fr070": (("cases/lee_fr101_coarse.toml",
                     _SHORT_FLUME + ['body.0.shape={type="block",length=0.04,height=0.012}',
                                     f"body.0.motion.speed={0.7 * _C0!r}", "time.end=0.5"]),
                    "a block with vertical edges at Fr 0.7: separation"),
    "oscillating_large": (("cases/oscillating_large.toml", []),
                          "an oscillating MSD, a bump 0.3 h tall swept over its length at Fr 0.63"),
    "oscillating_tall": (("cases/oscillating_large.toml", ["body.0.shape.height=0.05"]),
                         "the same with the bump h/2 tall"),
    "lee_fr082": (_lee(0.82), "Lee's semi-ellipse at Fr 0.82"),
    "lee_fr101": (_lee(1.01), "Lee's semi-ellipse at Fr 1.01"),
    "lee_fr120": (_lee(1.2), "Lee's semi-ellipse at Fr 1.2 (supercritical)"),
    "lee_fr150": (_lee(1.5), "Lee's semi-ellipse at Fr 1.5 (supercritical)"),
}

# name: overrides; one change each from the default.
VARIANTS = {
    "default": [],
    "no stabiliser": ["stabiliser=[]"],
    "artificial viscosity 0.1 alone": ['stabiliser=[{type="artificial_viscosity",alpha=0.1}]'],
    "plain gradient (λ = 0)": ["physics.min_pressure_weight=0"],
    "minimum pressure λ = 1": ["physics.min_pressure_weight=1"],
    "no correction matrix": ["physics.correction_matrix=false"],
    "Wendland kernel": ['kernel.type="wendland"'],
    "k_c = 5": ["physics.sound_speed_factor=5"],
    "k_c = 10": ["physics.sound_speed_factor=10"],
}

# At half the scenes' l0 (8 times the cost): the default and the parts switched off.
FINE_VARIANTS = ["default", "no stabiliser", "plain gradient (λ = 0)", "no correction matrix"]

COLUMNS = ["id", "scene", "variant", "resolution", "case", "overrides", "status", "error", "outcome",
           "t_reached", "t_end", "cause", "max_compression", "min_pair_distance", "max_speed", "volume_change",
           "particles", "steps", "wall_seconds"]


LEVELS = ("full", "base", "coarse")


def points(source, level="full"):
    """The grid: "full", every scene with every variant at its l0, and with
    FINE_VARIANTS at half of it; "base", at the scenes' l0 only (a ninth of
    the full grid's cost); "coarse": the CI slice, the dam break to 0.3 s
    with the default and no stabiliser at the scene's l0."""
    source = Path(source)
    if level not in LEVELS:
        raise ValueError(f"level = {level!r} is not one of {', '.join(LEVELS)}")
    if level == "coarse":
        scenes, variants, halves = {"dam_break": SCENES["dam_break"]}, ["default", "no stabiliser"], [1]
    else:
        scenes, variants, halves = SCENES, list(VARIANTS), [1, 2] if level == "full" else [1]
    out = []
    for scene, ((case, overrides), _) in scenes.items():
        from . import _core
        l0 = _core.load_case(str(source / case), overrides).l0
        for half in halves:
            for variant in (variants if half == 1 else FINE_VARIANTS):
                extra = ["time.end=0.3"] if level == "coarse" else []
                out.append({"case": str((source / case).resolve()), "scene": scene, "variant": variant,
                            "resolution": f"l0 = {l0 / half:g} m",
                            "overrides": overrides + VARIANTS[variant] + extra +
                                         ([f"scene.l0={l0 / half!r}"] if half != 1 else []) +
                                         ["time.output_interval=0"]})
    return out


def _worst(diagnostics: Path):
    """The run's worst figures from diagnostics.csv, and its volume change."""
    with open(diagnostics) as f:
        rows = [{k: float(v) for k, v in r.items()} for r in csv.DictReader(f)]
    if not rows:
        return {}
    return {"max_compression": max(r["max_compression"] for r in rows),
            "min_pair_distance": min(r["min_pair_distance"] for r in rows),
            "max_speed": max(r["max_speed"] for r in rows),
            "volume_change": rows[-1]["volume"] / rows[0]["volume"] - 1}


def run_cell(point, out, threads):
    """One cell: run to the end or the failure; a row of COLUMNS. status
    "ok" when the run was measured (survived or failed), "error" when it
    could not be (bad input, a lost worker)."""
    from . import _core, run

    pid = _sweep.point_id(point)
    d = Path(out) / pid
    row = {k: "" for k in COLUMNS}
    row.update(id=pid, scene=point["scene"], variant=point["variant"], resolution=point["resolution"],
               case=point["case"], overrides="; ".join(point["overrides"]))
    try:
        case = _core.load_case(point["case"], point["overrides"])
        d.mkdir(parents=True, exist_ok=True)
        try:
            run(case, d / "run", threads=threads, progress=False)
            row.update(outcome="survived")
        except _core.RunError as e:
            row.update(outcome="failed", cause=str(e).split("): ", 1)[-1])
            if not (d / "run" / "run.json").exists():  # it failed in the relaxation, before t = 0
                row.update(status="ok", t_reached=0.0, t_end=case.t_end, steps=0, cause=f"in the relaxation: {e}")
                return row
        record = json.loads((d / "run" / "run.json").read_text())
        row.update(status="ok", t_reached=record["t_end"], t_end=case.t_end, particles=record["particles"]["total"],
                   steps=record["steps"], wall_seconds=record["wall_seconds"], **_worst(d / "run" / "diagnostics.csv"))
    except Exception as e:  # noqa: BLE001 - a cell that cannot run is a row, not a lost map
        row.update(status="error", error=f"{type(e).__name__}: {e}".strip())
        d.mkdir(parents=True, exist_ok=True)
        (d / "error.txt").write_text(traceback.format_exc())
    return row


def _cell(r):
    if r["status"] != "ok":
        return f"error: {r['error']}"
    relaxation = r.get("max_compression", "") == ""  # failed before t = 0: no diagnostics
    worst = "" if relaxation else \
        f"n/n0−1 {float(r['max_compression']):.2f}, pair {float(r['min_pair_distance']):.2f} l0"
    if r["outcome"] == "survived":
        return f"✓ ({worst})"
    cause = r["cause"]
    for key, short in (("compressed", "compressed"), ("neighbour", "pair collapse"), ("left the domain", "left the domain"),
                       ("non-finite", "non-finite"), ("moved", "jump > l0")):
        if key in cause:
            cause = short
            break
    if relaxation:
        return f"**✗ in the relaxation** ({cause})"
    return f"**✗ {float(r['t_reached']):.3f} s** {cause} ({worst})"


def write_docs(rows, docs: Path, source: Path, level: str):
    """docs/stability.md (and stability.png): a scene and resolution a row,
    a variant a column."""
    docs = Path(docs)
    docs.mkdir(parents=True, exist_ok=True)
    variants = [v for v in VARIANTS if any(r["variant"] == v for r in rows)]
    scenes = [s for s in SCENES if any(r["scene"] == s for r in rows)]
    try:
        commit = subprocess.run(["git", "-C", str(source), "rev-parse", "--short", "HEAD"], capture_output=True,
                                text=True, timeout=30).stdout.strip() or "unknown commit"
    except (OSError, subprocess.SubprocessError):
        commit = "unknown commit"
    lines = ["# Stability map", "",
             f"*Generated by `python -m mpe stability{' --level base' if level == 'base' else ''} --docs docs` "
             f"({level} grid) at {commit}, "
             f"{datetime.date.today().isoformat()}; do not edit by hand.*", "",
             "Each scene run with one change from the default at a time, to its end or until the stability "
             "monitor or the step stops it (README, \"The stability monitor\"). A cell: ✓ survived, or ✗ the "
             "time and cause of the failure; in brackets the worst compression n/n0 − 1 and the closest pair "
             "over the run (the monitor stops a run at 0.3 and 0.02 l0).", ""]
    for s in scenes:
        lines.append(f"- `{s}`: {SCENES[s][1]} (`{SCENES[s][0][0]}`" +
                     (f" with {', '.join('`' + o + '`' for o in SCENES[s][0][1])})" if SCENES[s][0][1] else ")"))
    lines.append("")
    by = {(r["scene"], r["resolution"], r["variant"]): r for r in rows}
    labels = list(dict.fromkeys((r["scene"], r["resolution"]) for r in rows))
    lines.append("| scene | l0 | " + " | ".join(variants) + " |")
    lines.append("|---|---|" + "---|" * len(variants))
    for scene, res in labels:
        cells = [_cell(by[(scene, res, v)]) if (scene, res, v) in by else "" for v in variants]
        lines.append(f"| {scene} | {res.removeprefix('l0 = ')} | " + " | ".join(cells) + " |")
    lines.append("")
    survived = {v: sum(1 for r in rows if r["variant"] == v and r.get("outcome") == "survived") for v in variants}
    total = {v: sum(1 for r in rows if r["variant"] == v) for v in variants}
    lines += ["Cells survived, by variant: " + ", ".join(f"{v} {survived[v]}/{total[v]}" for v in variants) + ".", ""]
    _plot(rows, labels, variants, docs / "stability.png")
    lines += ["![stability map](stability.png)", ""]
    (docs / "stability.md").write_text("\n".join(lines))
    return docs / "stability.md"


def _plot(rows, labels, variants, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    grid = np.full((len(labels), len(variants)), np.nan)
    for r in rows:
        if r["status"] != "ok":
            continue
        i, j = labels.index((r["scene"], r["resolution"])), variants.index(r["variant"])
        grid[i, j] = float(r["t_reached"]) / float(r["t_end"]) if r["outcome"] == "failed" else 1.0
    # Survived: green; failed: red, the darker the sooner; could not run: grey.
    rgb = np.full(grid.shape + (3,), 0.85)
    for (i, j), f in np.ndenumerate(grid):
        if not np.isnan(f):
            rgb[i, j] = (0.30, 0.69, 0.31) if f == 1 else plt.cm.Reds(0.35 + 0.6 * (1 - f))[:3]
    fig, ax = plt.subplots(figsize=(1.2 * len(variants) + 3, 0.5 * len(labels) + 2))
    ax.imshow(rgb, aspect="auto")
    ax.set_xticks(range(len(variants)), variants, rotation=35, ha="right")
    ax.set_yticks(range(len(labels)), [f"{s}, {r}" for s, r in labels])
    for i in range(len(labels)):
        for j in range(len(variants)):
            if not np.isnan(grid[i, j]):
                ax.text(j, i, "✓" if grid[i, j] == 1 else f"✗ {grid[i, j]:.2f}", ha="center", va="center", fontsize=8)
    ax.set_xlabel("✓ survived; ✗ failed, at this fraction of the run")
    ax.set_title("Stability map")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def stability_map(source, out, docs=None, *, level="full", scheduler=None, workers=None, threads=None, log=print):
    """Run the grid as a sweep into `out` (stability.csv there); with `docs`,
    write docs/stability.md and stability.png. Returns the rows."""
    rows = _sweep.sweep(points(source, level), out, scheduler=scheduler, workers=workers, threads=threads,
                        csv_name="stability.csv", log=log, run=run_cell, columns=COLUMNS)
    if docs:
        write_docs(rows, docs, Path(source), level)
    return rows

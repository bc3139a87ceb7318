"""Sweeps: a grid of runs, one Dask task per simulation, gathered into one CSV.

A grid is every combination of the cases, the --l0 values and the values
given to each --set key (a key given once is fixed, a key given several
times is an axis). Each point runs in a Dask worker: a case with one body is
validated against its reference (python -m mpe validate: its error metrics
and the run's cost), any other case is run to its end (the cost only). A
point that fails becomes a row with its error; a point already finished in
the output directory is read back instead of being run again, so a sweep
that was stopped resumes where it was.
"""
from __future__ import annotations

import csv
import hashlib
import itertools
import json
import math
import os
import time
import traceback
from pathlib import Path

# Columns of results.csv, in order.
COLUMNS = [
    "id", "study", "variant", "case", "l0", "l0_over_h", "overrides", "status", "error",
    "particles", "steps", "dt", "particle_steps", "wall_seconds", "setup_seconds",
    "threads", "us_core_per_particle_step",
    "max_error_over_A", "max_diff_second_order",
    "crest_a_over_h", "crest_height_change", "crest_speed_error_kdv", "crest_speed_error_laitone",
    "wavelength_error",
]


def grid(cases, l0s=(), sets=()):
    """The points of the grid: dicts (case, overrides), overrides a list of
    "key=value" strings. sets: "key=value" strings, a key repeated is an axis."""
    axes: dict[str, list[str]] = {}
    for s in sets:
        key, sep, value = s.partition("=")
        if not sep or not key.strip():
            raise ValueError(f"--set '{s}' is not KEY=VALUE")
        axes.setdefault(key.strip(), []).append(value.strip())
    l0_axis = [[f"scene.l0={float(v)!r}"] for v in l0s] or [[]]
    keys = list(axes)
    points = []
    for case in cases:
        for l0 in l0_axis:
            for values in itertools.product(*(axes[k] for k in keys)):
                points.append({"case": str(case), "overrides": [f"{k}={v}" for k, v in zip(keys, values)] + l0})
    return points


def point_id(point) -> str:
    """A name for the point that changes when its case file, overrides or
    profile times do."""
    text = Path(point["case"]).read_text()
    key = text + "\0" + "\0".join(point["overrides"]) + "\0" + repr(point.get("T"))
    digest = hashlib.sha1(key.encode()).hexdigest()[:12]
    return f"{Path(point['case']).stem}-{digest}"


def _crest(m, key):
    c = m.get("leading_crest") or {}
    v = c.get(key)
    return v if v is not None else ""


def _row(point, pid, columns=COLUMNS, **values):
    """A row of results.csv for `point`: its names, the rest empty unless given."""
    row = {k: "" for k in columns}
    row.update(id=pid, study=point.get("study", ""), variant=point.get("variant", ""), case=point["case"],
               overrides="; ".join(point["overrides"]), **values)
    return row


def run_point(point, out, threads):
    """Run one point into out/<id>/ and return its row (never raises: a
    failure is a row with status "error")."""
    from . import _core
    from .validation import validate

    pid = point_id(point)
    d = Path(out) / pid
    row = _row(point, pid, threads=threads)
    try:
        case = _core.load_case(point["case"], point["overrides"])
        row.update(l0=case.l0, l0_over_h=case.l0 / case.depth)
        d.mkdir(parents=True, exist_ok=True)
        if len(case.bodies) == 1:
            m = validate(case, d, T=point.get("T"), threads=threads, progress=False)
            r = m["run"]
            row.update(max_error_over_A=m.get("max_error_over_A", ""),
                       max_diff_second_order=m.get("max_diff_second_order", ""),
                       crest_a_over_h=_crest(m, "a_over_h"),
                       crest_height_change=_crest(m, "height_change"),
                       crest_speed_error_kdv=_crest(m, "speed_error"),
                       crest_speed_error_laitone=_crest(m, "speed_error_laitone"),
                       wavelength_error=(m.get("oscillation") or {}).get("wavelength_error", ""))
            particles, steps, wall, setup = r["particles"]["total"], r["steps"], r["wall_seconds"], r["setup_seconds"]
            dt = r["dt"]
        else:
            from . import run
            start = time.perf_counter()
            s = run(case, d / "run", threads=threads, progress=False)
            total = time.perf_counter() - start
            particles, steps, wall, dt = s["particles"], s["steps"], s["wall_seconds"], s["dt"]
            setup = max(total - wall, 0.0)
        row.update(status="ok", particles=particles, steps=steps, dt=dt, particle_steps=particles * steps,
                   wall_seconds=wall, setup_seconds=setup,
                   us_core_per_particle_step=wall * threads * 1e6 / max(particles * steps, 1))
    except Exception as e:  # noqa: BLE001 - a failed run is a row, not a lost sweep
        row.update(status="error", error=f"{type(e).__name__}: {e}".strip())
        d.mkdir(parents=True, exist_ok=True)
        (d / "error.txt").write_text(traceback.format_exc())
    return row


def _save_row(out: Path, row):
    d = out / row["id"]
    d.mkdir(parents=True, exist_ok=True)
    tmp = d / "row.json.tmp"
    tmp.write_text(json.dumps(row, default=float))
    tmp.replace(d / "row.json")  # whole or not at all


def _finished(out: Path, pid):
    f = out / pid / "row.json"
    if not f.exists():
        return None
    row = json.loads(f.read_text())
    return row if row.get("status") == "ok" else None  # failed points run again


def write_csv(path: Path, rows, columns=COLUMNS):
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=columns)
        w.writeheader()
        for r in rows:
            w.writerow({k: r.get(k, "") for k in columns})


def check_workers(workers):
    """--workers must be in [1, 4 x the cores]; returns it."""
    cores = os.cpu_count() or 1
    if not 1 <= workers <= 4 * cores:
        raise ValueError(f"--workers = {workers} is out of range [1, {4 * cores}]")
    return workers


def sweep(points, out, *, scheduler=None, workers=None, threads=None, csv_name="results.csv", log=print,
          run=run_point, columns=COLUMNS):
    """Run `points` (from grid()) on a Dask cluster: the one at `scheduler`
    (an address), else a LocalCluster of `workers` processes. threads:
    OpenMP threads per run (default: the cores shared among the workers).
    Returns the rows, in the order of `points`; writes out/results.csv after
    every finished point. run(point, out, threads) -> row with `columns`
    (default run_point, the metrics of COLUMNS; mpe.stability has its own)."""
    from dask.distributed import Client, LocalCluster, as_completed

    out = Path(out).resolve()
    out.mkdir(parents=True, exist_ok=True)
    points = [dict(p, case=str(Path(p["case"]).resolve())) for p in points]
    ids = [point_id(p) for p in points]
    if len(set(ids)) != len(ids):
        raise ValueError("the grid names the same point twice")
    cores = os.cpu_count() or 1
    if scheduler is None:
        workers = check_workers(workers or 1)
    threads = threads or max(1, cores // (workers or 1))
    if not 1 <= threads <= 4096:
        raise ValueError(f"--threads = {threads} is out of range [1, 4096]")
    rows = {pid: _finished(out, pid) for pid in ids}
    pending = [(p, pid) for p, pid in zip(points, ids) if rows[pid] is None]
    log(f"sweep: {len(points)} points, {len(points) - len(pending)} already done, {len(pending)} to run")

    def flush():
        write_csv(out / csv_name, [rows[pid] for pid in ids if rows[pid] is not None], columns)

    flush()
    if pending:
        cluster = None
        if scheduler is None:
            cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                   dashboard_address=None)
            client = Client(cluster)
        else:
            client = Client(scheduler)
        try:
            futures = {client.submit(run, p, str(out), threads, key=f"mpe-{pid}", pure=False): (p, pid)
                       for p, pid in pending}
            for fut in as_completed(futures):
                p, pid = futures[fut]
                try:
                    row = fut.result()
                except Exception as e:  # noqa: BLE001 - the worker itself died
                    row = _row(p, pid, columns, status="error", error=f"worker lost: {type(e).__name__}: {e}")
                rows[pid] = row
                _save_row(out, row)
                flush()
                log(f"  {pid}: {row['status']}" + (f" ({row['error']})" if row["error"] else
                                                   f", {float(row['wall_seconds'] or 0):.1f} s"))
        finally:
            client.close()
            if cluster is not None:
                cluster.close()
    return [rows[pid] for pid in ids]


# --------------------------------------------------------------------------
# Speed against accuracy
# --------------------------------------------------------------------------
# Study 1 (the small Gaussian against linear theory, at the study's profile
# times; l0 = h/20 to h/40) and the Lee Fr = 1.01 soliton's speed against
# Laitone's on the 4 m flume of the peer comparison (README, Performance;
# l0 = 5 to 2.5 mm), each at four resolutions, for the default, the former
# default stabiliser, the default at a larger time step (Courant 0.5
# against 0.3: the cost of a step is the same, the steps are 0.6 as many),
# and the default with twice the sound speed (k_c = 10: half the weak
# compressibility, twice the steps; method.md §3 allows no less than 5).
def speed_accuracy_points(source, level="full"):
    from . import studies

    source = Path(source)
    variants = [("default", studies.STABILISERS[0][1]), ("former default", studies.STABILISERS[6][1]),
                ("default, Courant 0.5", studies.STABILISERS[0][1] + ["time.courant=0.5"]),
                ("default, sound speed 10 √(gh)", studies.STABILISERS[0][1] + ["physics.sound_speed_factor=10"])]
    # h/60 and Lee at 2 mm (the paper's) would double the grid's cost (about
    # 50 min on 2 cores as it is); the studies run those.
    small = [20, 25, 30, 40] if level == "full" else [20, 25]
    lee = [0.005, 0.004, 0.003, 0.0025] if level == "full" else [0.005, 0.004]
    lee_scene = ["scene.tank.length=4.0", "body.0.x_center=0.5", "time.end=4.0" if level == "full" else "time.end=1.5"]
    small_scene = [] if level == "full" else studies.SMALL_COARSE
    small_T = studies.MICHELE_T if level == "full" else studies.SMALL_COARSE_T
    small_case = source / "cases" / "gaussian_small.toml"
    h = studies._case(source, "gaussian_small", []).depth
    points = []
    for variant, overrides in variants:
        for n in small:
            points.append({"study": "small_gaussian", "variant": variant, "T": small_T, "case": str(small_case),
                           "overrides": list(overrides) + small_scene + [f"scene.l0={h / n!r}"]})
        for l0 in lee:
            points.append({"study": "lee_fr101", "variant": variant, "case": str(source / "cases" / "lee_fr101.toml"),
                           "overrides": list(overrides) + lee_scene + [f"scene.l0={l0!r}"]})
    return points


# Line colours by the first key a variant's name contains.
COLOURS = [("Courant", "tab:blue"), ("sound", "tab:green"), ("former", "tab:orange"), ("default", "k")]


def plot_speed_accuracy(rows, path):
    """Error against wall seconds and against particle-steps, one panel
    each for study 1 and the Lee soliton, a line per variant; the default
    drawn bold."""
    from .plot import _figure

    fig = _figure(1100, 800)
    axes = fig.subplots(2, 2)
    panels = [("small_gaussian", "max_error_over_A", "study 1: max |η − η_lin| / A"),
              ("lee_fr101", "crest_speed_error_laitone", "Lee Fr 1.01: |crest speed − Laitone| / Laitone")]
    for r, (study, key, label) in enumerate(panels):
        for c, (xkey, xlabel) in enumerate([("wall_seconds", "wall seconds"), ("particle_steps", "particle-steps")]):
            ax = axes[r][c]
            for variant in sorted({row["variant"] for row in rows if row["study"] == study},
                                  key=lambda v: v != "default"):
                pts = sorted((float(row[xkey]), abs(float(row[key])), float(row["l0_over_h"]))
                             for row in rows if row["study"] == study and row["variant"] == variant
                             and row["status"] == "ok" and row[key] not in ("", None)
                             and math.isfinite(float(row[key])))
                if not pts:
                    continue
                x, y, l = zip(*pts)
                default = variant == "default"
                colour = next(c for key, c in COLOURS if key in variant)
                ax.loglog(x, y, "o-" if default else "s--", lw=2.2 if default else 1.0,
                          color=colour, label=variant + (" (current)" if default else ""))
                for xi, yi, li in zip(x, y, l):
                    ax.annotate(f"h/{1 / li:.0f}", (xi, yi), textcoords="offset points", xytext=(4, 4), fontsize=7)
            ax.set_xlabel(xlabel)
            ax.set_ylabel(label)
            ax.grid(True, which="both", lw=0.3)
            ax.legend(fontsize=8)
    fig.savefig(path)
    return path


def speed_accuracy(source, docs, out, *, level="full", scheduler=None, workers=None, threads=None, log=print):
    """Run the speed-against-accuracy grid as a sweep and write
    DOCS/speed_accuracy.csv and DOCS/speed_accuracy.png."""
    docs = Path(docs)
    docs.mkdir(parents=True, exist_ok=True)
    rows = sweep(speed_accuracy_points(source, level), out, scheduler=scheduler, workers=workers, threads=threads,
                 log=log)
    write_csv(docs / "speed_accuracy.csv", rows)
    plot_speed_accuracy(rows, docs / "speed_accuracy.png")
    return rows

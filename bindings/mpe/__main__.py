"""python -m mpe: plot a run directory, validate a case against its
reference, run the validation studies.

  python -m mpe plot RUN_DIR         gauges.png, diagnostics.png and a snapshot PNG of a run
  python -m mpe validate CASE.toml   figures, error table and metrics of a case
  python -m mpe studies              the validation studies (docs/validation.md)
  python -m mpe economy              the whole scenes against the economised ones (docs/economy_*.md)
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path


def _plot(args) -> int:
    from . import plot
    from .io import open_run

    run = open_run(args.run_dir)
    out = Path(args.out) if args.out else run.path
    out.mkdir(parents=True, exist_ok=True)
    if len(run) == 0:
        raise ValueError(f"'{run.path}' holds no frames")
    written = []
    if (run.path / "gauges.csv").exists():
        written.append(out / "gauges.png")
        plot.gauges(run, written[-1])
    if (run.path / "diagnostics.csv").exists():
        written.append(out / "diagnostics.png")
        plot.diagnostics(run.path, written[-1])
    frames = args.frame if args.frame else [-1]
    for i in frames:
        index = i % len(run) if -len(run) <= i < len(run) else i
        name = f"snapshot_{args.field}.png" if frames == [-1] else f"snapshot_{args.field}_{index:06d}.png"
        written.append(out / name)
        window = tuple(args.window) if args.window else None
        plot.snapshot(run, written[-1], frame=i, field=args.field, window=window)
    for f in written:
        print(f)
    return 0


def _validate(args) -> int:
    from . import _core
    from .validation import validate

    overrides = list(args.set or [])
    if args.l0:
        overrides.append(f"scene.l0={args.l0!r}")
    case = _core.load_case(args.case, overrides)
    out = Path(args.out) if args.out else Path("out") / "validate" / case.name
    m = validate(case, out, T=args.T, threads=args.threads, progress=None, second_order=args.second_order)
    print((out / "table.md").read_text())
    if "max_diff_second_order" in m:
        print(f"largest |crest or trough - second order| / h = {m['max_diff_second_order']:.4f}")
    print(f"max |eta - eta_lin| / A = {m['max_error_over_A']:.4f}; "
          f"{m['run']['particles']['total']} particles, {m['run']['steps']} steps, "
          f"{m['run']['wall_seconds']:.1f} s")
    if "leading_crest" in m:
        c = m["leading_crest"]
        print(f"leading crest a/h = {c['a_over_h']:.4f}, speed {c['speed']:.4f} m/s, "
              f"KdV {c['kdv_speed']:.4f} m/s ({100 * c['speed_error']:+.2f} %), "
              f"Laitone {c['laitone_speed']:.4f} m/s ({100 * c['speed_error_laitone']:+.2f} %), "
              f"third order {c['third_order_speed']:.4f} m/s ({100 * c['speed_error_third_order']:+.2f} %), "
              f"exact {c['exact_speed']:.4f} m/s ({100 * c['speed_error_exact']:+.2f} %)")
    if "oscillation" in m:
        o = m["oscillation"]
        print(f"wavelength {o['wavelength_mpe']:.4f} m, dispersion relation "
              f"{o['wavelength_dispersion']:.4f} m ({100 * o['wavelength_error']:+.2f} %)")
    print(f"written: {out}/ (PNGs, table.md, metrics.json)")
    return 0


def _studies(args) -> int:
    from . import studies

    level = "coarse" if args.coarse else "full"
    if args.lee:
        studies.LEE_FR = args.lee
    if args.set:
        # A change to every study: its figures are not the default's.
        if args.docs or not args.out:
            raise ValueError("--set: give --out for these runs and no --docs (docs/validation.md "
                             "holds the defaults' figures)")
        studies.OVERRIDES = list(args.set)
    out = Path(args.out) if args.out else Path("out") / f"studies_{level}"
    source = Path(args.source).resolve()
    # Studies 6 and 7 keep per-variant and per-case records, the data behind their tables, with the docs.
    records = Path(args.docs) / "validation" if args.docs else None
    done = studies.run_studies(source, out, only=args.only, level=level, threads=args.threads,
                               reuse=args.reuse, records=records, workers=args.workers)
    for name, (_, table) in done.items():
        print(f"## {studies.STUDIES[name][0]}\n\n{table}")
    if args.docs:
        print("written:", studies.write_docs(out, Path(args.docs), source, studies=list(done)))
    return 0


def _sweep(args) -> int:
    from . import sweep

    out = Path(args.out)
    if args.speed_accuracy:
        if args.cases or args.l0 or args.set:
            raise ValueError("--speed-accuracy runs its own grid: give no cases, --l0 or --set")
        rows = sweep.speed_accuracy(Path(args.source).resolve(), Path(args.speed_accuracy), out,
                                    level="coarse" if args.coarse else "full", scheduler=args.scheduler,
                                    workers=args.workers, threads=args.threads)
        print(f"written: {args.speed_accuracy}/speed_accuracy.csv, speed_accuracy.png")
    else:
        if not args.cases:
            raise ValueError("give at least one case (or --speed-accuracy DOCS)")
        points = sweep.grid(args.cases, args.l0 or (), args.set or ())
        rows = sweep.sweep(points, out, scheduler=args.scheduler, workers=args.workers, threads=args.threads)
    failed = [r for r in rows if r["status"] != "ok"]
    print(f"written: {out / 'results.csv'} ({len(rows) - len(failed)} ok, {len(failed)} failed)")
    return 1 if failed else 0


def _stability(args) -> int:
    from . import stability

    level = "coarse" if args.coarse else args.level
    out = Path(args.out or f"out/stability_{level}")
    rows = stability.stability_map(Path(args.source).resolve(), out, args.docs, level=level, scheduler=args.scheduler,
                                   workers=args.workers, threads=args.threads)
    errors = [r for r in rows if r["status"] != "ok"]
    failed = [r for r in rows if r["status"] == "ok" and r["outcome"] == "failed"]
    print(f"written: {out / 'stability.csv'} ({len(rows) - len(errors) - len(failed)} survived, {len(failed)} "
          f"failed, {len(errors)} could not run)" + (f"; {Path(args.docs) / 'stability.md'}" if args.docs else ""))
    return 1 if errors else 0


def _economy(args) -> int:
    from . import economy

    rows = economy.run(coarse=args.coarse, cases=args.cases, threads=args.threads, docs=args.docs,
                       source=Path(args.source), out=Path(args.out), control=args.control)
    if args.docs:
        print(f"written: {Path(args.docs) / ('economy_' + ('coarse' if args.coarse else 'paper') + '.md')}")
    return 0 if rows else 2


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m mpe", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("plot", help="write gauges.png and a snapshot PNG of a run directory")
    p.add_argument("run_dir", help="directory written by `mpe run` or mpe.run")
    p.add_argument("--field", default="velocity",
                   help="colour of the snapshot: velocity, pressure, number_density, free_surface")
    p.add_argument("--frame", type=int, action="append",
                   help="frame index to draw (repeatable; default: the last frame)")
    p.add_argument("--window", type=float, nargs=2, metavar=("X0", "X1"),
                   help="draw only x0 <= x <= x1 (m)")
    p.add_argument("--out", help="directory for the PNGs (default: the run directory)")
    p.set_defaults(func=_plot)

    v = sub.add_parser("validate", help="run a case and compare it with its reference solution")
    v.add_argument("case", help="TOML case with one body (translating, instantaneous or oscillating)")
    v.add_argument("--l0", type=float, help="particle spacing (m), overriding the case's")
    v.add_argument("--set", action="append", metavar="KEY=VALUE", help="override a case key (repeatable)")
    v.add_argument("--T", type=float, nargs="+", help="profile times as T = t sqrt(g/h) (default: 3 to the end)")
    v.add_argument("--out", help="output directory (default out/validate/<case name>)")
    v.add_argument("--threads", type=int, help="OpenMP threads (default: all cores)")
    v.add_argument("--second-order", action="store_true",
                   help="compare the profiles with second-order theory too (a smooth bed clear of Fr = 1)")
    v.set_defaults(func=_validate)

    s = sub.add_parser("studies", help="run the validation studies; --docs rewrites docs/validation.md")
    s.add_argument("--only", nargs="+", choices=["small_gaussian", "paper_gaussian", "lee", "oscillating",
                                                 "sensitivity", "stabilisers", "cases", "long_waves"],
                   help="run only these studies")
    s.add_argument("--coarse", action="store_true", help="the small versions the tests run")
    s.add_argument("--docs", help="write DOCS/validation.md and DOCS/validation/*.png")
    s.add_argument("--source", default=".", help="repository root holding cases/ (default: .)")
    s.add_argument("--out", help="directory for the runs (default out/studies_<level>)")
    s.add_argument("--threads", type=int, help="OpenMP threads (default: all cores)")
    s.add_argument("--workers", type=int, default=1,
                   help="studies 6 and 7: run their variants or cases in this many Dask processes at "
                        "once (default 1)")
    s.add_argument("--lee", nargs="+", choices=["101", "082", "089"],
                   help="Froude numbers of the Lee study (default: all three)")
    s.add_argument("--reuse", action="store_true",
                   help="keep the metrics of runs already in --out for the same case and l0 (studies "
                        "6 and 7: the variants and cases already recorded under DOCS/validation/)")
    s.add_argument("--set", action="append", metavar="KEY=VALUE",
                   help="override a key in every case of every study (repeatable), a controlled run of "
                        "the set; needs --out, refuses --docs")
    s.set_defaults(func=_studies)

    w = sub.add_parser("sweep", help="run a grid of cases as Dask tasks, one CSV of their metrics and cost")
    w.add_argument("cases", nargs="*", help="TOML cases")
    w.add_argument("--l0", type=float, nargs="+", help="particle spacings (m): an axis of the grid")
    w.add_argument("--set", action="append", metavar="KEY=VALUE",
                   help="override a case key; a key given several times is an axis of the grid")
    w.add_argument("--out", default="out/sweep", help="directory for the runs and results.csv (default out/sweep)")
    w.add_argument("--scheduler", metavar="ADDRESS",
                   help="a running Dask scheduler (tcp://host:8786); default: a LocalCluster on this machine")
    w.add_argument("--workers", type=int, default=1,
                   help="LocalCluster worker processes, one run each at a time (default 1)")
    w.add_argument("--threads", type=int, help="OpenMP threads per run (default: the cores over the workers)")
    w.add_argument("--speed-accuracy", metavar="DOCS",
                   help="run the speed-against-accuracy grid (study 1 and the Lee soliton, four resolutions, "
                        "four method variants) and write DOCS/speed_accuracy.csv and .png")
    w.add_argument("--coarse", action="store_true", help="with --speed-accuracy: a small grid that runs in minutes")
    w.add_argument("--source", default=".", help="repository root holding cases/ (default: .)")
    w.set_defaults(func=_sweep)

    m = sub.add_parser("stability", help="run the stability map: scenes where methods fail, one change of the "
                                         "method at a time; --docs writes DOCS/stability.md")
    m.add_argument("--coarse", action="store_true", help="the CI slice: the dam break, two variants, 0.3 s")
    m.add_argument("--level", choices=["full", "base"], default="full",
                   help="full: every scene and variant at the scenes' l0, and the default and the parts switched "
                        "off at half of it; base: the scenes' l0 only (a ninth of the cost)")
    m.add_argument("--docs", help="write DOCS/stability.md and DOCS/stability.png")
    m.add_argument("--out", help="directory for the runs and stability.csv (default out/stability_<level>)")
    m.add_argument("--source", default=".", help="repository root holding cases/ (default: .)")
    m.add_argument("--scheduler", metavar="ADDRESS", help="a running Dask scheduler (default: a LocalCluster)")
    m.add_argument("--workers", type=int, default=1, help="LocalCluster worker processes (default 1)")
    m.add_argument("--threads", type=int, help="OpenMP threads per run (default: the cores over the workers)")
    m.set_defaults(func=_stability)

    e = sub.add_parser("economy", help="run each case whole and economised (scene.trim); --docs writes "
                                       "DOCS/economy_paper.md (or _coarse)")
    e.add_argument("--coarse", action="store_true", help="the coarse cases (minutes), not the paper's set-ups")
    e.add_argument("--cases", nargs="+", help="only these case names")
    e.add_argument("--docs", help="write DOCS/economy_<level>.md and .json")
    e.add_argument("--source", default=".", help="repository root holding cases/ (default: .)")
    e.add_argument("--threads", type=int, help="OpenMP threads (default: all cores)")
    e.add_argument("--out", default="out", help="OUT/economy_<level>/CASE.npz: both gauge series (default: out)")
    e.add_argument("--control", action="store_true",
                   help="also run each whole scene with g changed by 1e-13: how far its gauges part from "
                        "themselves where the flow does not repeat (a third run)")
    e.set_defaults(func=_economy)
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except (ValueError, FileNotFoundError, IndexError, KeyError) as e:
        print(f"python -m mpe {args.command}: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())

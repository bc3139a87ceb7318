"""python -m mpe plot RUN_DIR: the gauge plot and snapshots of a run, as PNGs."""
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
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except (ValueError, FileNotFoundError, IndexError, KeyError) as e:
        print(f"python -m mpe {args.command}: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())

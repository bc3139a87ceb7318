"""Scene economy, measured: each case run whole (scene.trim = false) and
economised (the default), their cost and how far their gauges differ.

  python -m mpe economy [--coarse] [--docs docs] [--threads N] [--control]

writes docs/economy_<level>.md: per case the particles, particle-steps and
wall time of both scenes, the modelled x-range, and the largest gauge
difference / h over the whole run, against the issue's aims (40 % fewer
particle-steps on the paper's set-ups, every gauge within 0.005 h); with
--control, also how far the whole scene's gauges part from themselves
under a change of g of the size of rounding.
"""
from __future__ import annotations

import json
import time as _time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import _core

# The paper's set-ups: Lee's 7.75 m flume over the paper's figure window (T
# = t sqrt(g/h) up to 100) and Michele's 6 m flume to T = 6.3; the shipped
# coarse variants for the quick table.
PAPER = {
    "lee_fr082": ["time.end=6.386"],
    "lee_fr089": ["time.end=6.386"],
    "lee_fr101": ["time.end=6.386"],
    "gaussian_michele": [],
    "gaussian_small": [],
    "demo": [],
}
COARSE = {
    "lee_fr101_coarse": [],
    "gaussian_michele_coarse": [],
}
AIM_SAVED, AIM_GAUGE = 0.40, 0.005
ROUNDING = 1e-13  # the control's relative change of g


@dataclass
class Row:
    name: str
    particles_whole: int
    particles: int
    steps: int
    seconds_whole: float
    seconds: float
    modelled: tuple
    whole: tuple
    gauge_diff_over_h: float
    peak_over_h: float
    particle_steps_whole: float = float("nan")  # computed (a freeze's dormant particles not counted)
    particle_steps: float = float("nan")
    measured_at: str = ""  # commit and date
    worst_gauge: str = ""   # where and when the gauges differ most
    worst_time: float = float("nan")  # s
    # The whole scene against itself with g changed by ROUNDING (compare's
    # control): how far the gauges of a flow that does not repeat itself
    # (a breaking wake) part under a change of the size of rounding. NaN: not run.
    control_diff_over_h: float = float("nan")

    @property
    def saved(self) -> float:
        """The particle-steps saved (rows written before freezing: the particles)."""
        if np.isfinite(self.particle_steps) and np.isfinite(self.particle_steps_whole):
            return 1 - self.particle_steps / self.particle_steps_whole
        return 1 - self.particles / self.particles_whole


def _run(case):
    start = _time.perf_counter()
    sim = _core.Simulation(case)
    while sim.time < case.t_end - 0.5 * sim.dt:
        sim.advance(min(case.t_end - sim.time, 0.05))
    return sim, sim.gauges, _time.perf_counter() - start


def _largest(a, b):
    """Index (sample, gauge) and size of the largest |a - b|, where both read."""
    diff = np.where(np.isnan(a) | np.isnan(b), -1.0, np.abs(a - b))
    k, g = np.unravel_index(np.argmax(diff), diff.shape)
    return k, g, diff[k, g]


def compare(case, threads=None, series=None, control=False) -> Row:
    """Run `case` whole and economised, each relaxed afresh (not read from
    the cache: the times are those of a first run, relaxation included).
    The whole one runs first and pays the fill's surface calibration, which
    the process then keeps for the other. series: a .npz path for both
    gauge series (t, names, whole, economised; m, and control), to look at where they differ.
    control: a third run, the whole scene with g changed by ROUNDING, which
    says how far the gauges part where the flow does not repeat itself."""
    if threads:
        _core.set_threads(int(threads))
    trim, cache, g = case.trim, case.settle_cache, case.g
    case.settle_cache = False
    try:
        case.trim = False
        whole, g_whole, t_whole = _run(case)
        case.trim = True
        cut, g_cut, t_cut = _run(case)
        if control:
            case.trim, case.g = False, g * (1 + ROUNDING)
            g_control = _run(case)[1]
    finally:
        case.trim, case.settle_cache, case.g = trim, cache, g
    eta_whole, eta_cut = g_whole.elevations, g_cut.elevations
    if eta_whole.shape != eta_cut.shape:
        raise RuntimeError(f"{case.name}: the two scenes sampled their gauges differently "
                           f"({eta_whole.shape} against {eta_cut.shape})")
    if series:
        Path(series).parent.mkdir(parents=True, exist_ok=True)
        extra = {"control": g_control.elevations} if control else {}
        np.savez(series, t=g_whole.t, names=np.array(g_whole.names), whole=eta_whole, economised=eta_cut, **extra)
    k, worst, largest = _largest(eta_whole, eta_cut)
    e = cut.economy
    return Row(case.name, whole.counts["total"], cut.counts["total"], cut.steps, t_whole, t_cut,
               tuple(e["modelled_x"]), tuple(e["full_x"]),
               float(largest / case.depth) if largest >= 0 else float("nan"),
               float(np.nanmax(np.abs(eta_whole)) / case.depth),
               particle_steps_whole=float(whole.economy["particle_steps"]),
               particle_steps=float(e["particle_steps"]),
               worst_gauge=g_whole.names[worst], worst_time=float(g_whole.t[k]),
               control_diff_over_h=_control(eta_whole, g_control.elevations) / case.depth
               if control else float("nan"))


def _control(whole, control) -> float:
    """The largest difference (m) over the samples both runs took (g's
    change may move the last step across the end)."""
    m = min(len(whole), len(control))
    return float(_largest(whole[:m], control[:m])[2])


def table(rows) -> str:
    lines = ["| case | modelled x (m) | of (m) | particles | of | particle-steps saved | wall s | of | "
             "largest gauge difference / h | where, when | rounding control / h | largest elevation / h |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r.name} | {r.modelled[0]:.3f} – {r.modelled[1]:.3f} | {r.whole[0]:.3f} – "
                     f"{r.whole[1]:.3f} | {r.particles:,} | {r.particles_whole:,} | {100 * r.saved:.0f} % | "
                     f"{r.seconds:.0f} | {r.seconds_whole:.0f} | {r.gauge_diff_over_h:.1e} | "
                     f"{r.worst_gauge or '?'}, {r.worst_time:.3f} s | "
                     f"{f'{r.control_diff_over_h:.1e}' if np.isfinite(r.control_diff_over_h) else '—'} | "
                     f"{r.peak_over_h:.3f} |")
    return "\n".join(lines)


def run(coarse=False, cases=None, threads=None, docs=None, source=Path("."), out=Path("out"), control=False) -> list:
    """Compare the chosen cases (all of the level's by default); with docs,
    rewrite DOCS/economy_<level>.md, keeping the rows of cases not rerun.
    Each case's two gauge series go to OUT/economy_<level>/<case>.npz;
    control: each case's rounding control too (compare)."""
    from .studies import _provenance

    chosen = COARSE if coarse else PAPER
    unknown = set(cases or ()) - set(chosen)
    if unknown:
        raise ValueError(f"unknown case(s) {sorted(unknown)}: choose from {sorted(chosen)}")
    rows = []
    for name, overrides in chosen.items():
        if cases and name not in cases:
            continue
        case = _core.load_case(str(Path(source) / "cases" / f"{name}.toml"), overrides)
        stamp = _provenance(source)  # before the run: the tree may change while it runs
        row = compare(case, threads, series=Path(out) / f"economy_{'coarse' if coarse else 'paper'}" / f"{name}.npz",
                      control=control)
        row.measured_at = stamp
        print(f"{name}: {row.particles} of {row.particles_whole} particles ({100 * row.saved:.0f} % of the "
              f"particle-steps saved), {row.seconds:.0f} s against {row.seconds_whole:.0f} s, "
              f"largest gauge difference {row.gauge_diff_over_h:.1e} h", flush=True)
        rows.append(row)
    if docs:
        write_docs(rows, Path(docs), coarse, threads, Path(source))
    return rows


def write_docs(rows, docs: Path, coarse: bool, threads, source: Path = Path(".")) -> Path:
    docs.mkdir(parents=True, exist_ok=True)
    level = "coarse" if coarse else "paper"
    path, record = docs / f"economy_{level}.md", docs / f"economy_{level}.json"
    done = {r.name for r in rows}
    kept = [Row(**d) for d in json.loads(record.read_text())] if record.exists() else []
    order = list(COARSE if coarse else PAPER)
    rows = sorted([r for r in kept if r.name not in done] + list(rows),
                  key=lambda r: order.index(r.name) if r.name in order else len(order))
    ok = all(r.gauge_diff_over_h <= AIM_GAUGE for r in rows)
    stamps = "; ".join(f"{r.name} at {r.measured_at}" for r in rows)
    text = [f"# Scene economy: the whole scene against the economised one ({level} resolution)", "",
            f"Written by `python -m mpe economy{' --coarse' if coarse else ''} --docs docs` "
            f"({stamps}; {threads or 'all'} threads). Each case runs twice, with `scene.trim = false` and with "
            "the default; the wall times are a first run's, the relaxation before t = 0 included (not read "
            "from the cache), on a shared machine; the whole scene runs first and pays the fill's surface "
            "calibration, which the process keeps for the other (README, \"Scene economy\").",
            "", table(rows), "",
            f"Aims: at least {100 * AIM_SAVED:.0f} % fewer particle-steps on the paper's set-ups, every "
            f"gauge within {AIM_GAUGE} h. Gauges: {'all within' if ok else 'not all within'} {AIM_GAUGE} h.",
            "", "The rounding control (`--control`) runs the whole scene once more with g changed by "
            f"{ROUNDING:g} of itself: where its gauges part from the whole scene's by more than the aim, "
            "the flow there (a breaking wake) does not repeat itself, and no scene, cut or whole, can be "
            "held to the aim; the economised scene's difference is to be read against it.", ""]
    path.write_text("\n".join(text))
    record.write_text(json.dumps([r.__dict__ for r in rows], indent=1))
    return path

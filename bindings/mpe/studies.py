"""The validation studies (docs/validation.md), each a set of validate() runs
of a shipped case with overrides, summarised in tables and figures.

python -m mpe studies [--only NAME ...] [--docs DIR] [--coarse]

--coarse runs the small versions the test suite runs (seconds to a minute
each) into a scratch directory; the full studies take about 1.5 hours on 2
cores and rewrite docs/validation.md with its figures.
"""
from __future__ import annotations

import json
import math
import shutil
from pathlib import Path

import numpy as np

from . import _core
from .validation import body_amplitude, markdown_table, profile_table, second_order_table, validate

# l0 of study 1 as fractions of h = 0.2 m (A = 0.005 m is h/40: the bed
# deforms, so even A < l0 is carried).
SMALL_RESOLUTIONS = {"full": [20, 30, 40, 60], "coarse": [20, 30]}
LEE_FR = ["101", "082", "089"]
# Lee: a flume cut to 5.6 m and 6 s (the gauges at 49.3 h and 70 h have seen
# the bump pass; nothing has come back from the walls).
LEE_CUT = {"full": ["scene.tank.length=5.6", "time.end=6.0"],
           "coarse": ["scene.l0=0.004", "scene.tank.length=4.0", "time.end=2.6"]}
SENSITIVITY = [
    ("defaults", []),
    ("free surface: number density only", ['free_surface.type="number_density"']),
    ("artificial viscosity on all pairs (no switch)", ['stabiliser.pairs="all"']),
    ("artificial viscosity: moving bed included (noslip)", ['stabiliser.walls="noslip"']),
    ("artificial viscosity: fluid pairs only (slip)", ['stabiliser.walls="slip"']),
    ("artificial viscosity alpha 0.02", ["stabiliser.alpha=0.02"]),
    ("sound speed factor 10", ["physics.sound_speed_factor=10"]),
    ("r_e = 4.0 l0", ["scene.re_over_l0=4.0"]),
    ("no settling before t = 0", ["scene.settle_time=0"]),
    ("rigid body instead of a deforming bed", ['body.0.mode="rigid"']),
    ("settling 2 s instead of 1 s", ["scene.settle_time=2.0"]),
]
MICHELE_T = [1.05, 4.2, 6.3]
# Study 2's target: |MPE - second order| of crests and troughs, in h, at the
# paper's resolution (the paper's MPE reaches 0.002-0.006 h, its Table 2).
MICHELE_TARGET = 0.003


def _case(source, name, overrides):
    return _core.load_case(str(source / "cases" / f"{name}.toml"), list(overrides))


def _validate(case, out_dir, reuse, **kw):
    """validate(); with `reuse`, from the measurements an earlier run of the
    same case and l0 left in out_dir (metrics and figures are recomputed)."""
    return validate(case, out_dir, reuse=reuse, **kw)


def _order(l0, err):
    """Observed order p of err ~ l0^p, least squares in log-log."""
    if len(l0) < 2:
        return math.nan
    return float(np.polyfit(np.log(l0), np.log(err), 1)[0])


def study_small_gaussian(source, out, level, threads=None, progress=None, reuse=False):
    base = _case(source, "gaussian_small", [])
    h, A = base.depth, body_amplitude(base)
    runs = []
    extra = [] if level == "full" else ["scene.tank.length=3.5", "gauge.3.x=3.0", "time.end=0.6"]
    T = MICHELE_T if level == "full" else [1.05, 4.2]
    for n in SMALL_RESOLUTIONS[level]:
        case = _case(source, "gaussian_small", [f"scene.l0={h / n!r}"] + extra)
        m = _validate(case, out / f"small_h{n}", reuse, T=T, threads=threads, progress=progress,
                     label=f"A = 0.005 m, l0 = h/{n}")
        runs.append((n, m))
    l0 = [h / n for n, _ in runs]
    full = [m["max_error_over_A"] for _, m in runs]
    rms = [max(r["rms_error_over_A"] for r in m["profiles"]) for _, m in runs]
    summary = {"l0": l0, "max_error_over_A": full, "rms_error_over_A": rms,
               "order": _order(l0, full), "order_rms": _order(l0, rms),
               "runs": {f"h/{n}": m for n, m in runs}}
    rows = [[f"h/{n}", f"{A / (h / n):.2f}", f"{m['run']['particles']['total']:,}",
             f"{m['run']['wall_seconds']:.0f}", f"{m['max_error_over_A']:.3f}", f"{e:.3f}"]
            + [f"{r['max_error_over_A']:.3f}" for r in m["profiles"]]
            for (n, m), e in zip(runs, rms)]
    table = markdown_table(["l0", "A / l0", "particles", "wall s", "max err / A", "rms err / A (worst T)"]
                           + [f"max err / A at T = {t}" for t in T], rows)
    _plot_convergence(np.array(l0) / h, full, rms, summary["order"], out / "small_convergence.png")
    table += (f"\nObserved order of the error against l0 (least squares over the resolutions): "
              f"{summary['order']:.2f} for the max, {summary['order_rms']:.2f} for the rms.\n")
    return summary, table


def _plot_convergence(x, err_max, err_rms, order, path):
    """Errors against x = l0 / h, log-log, with a first-order line."""
    from .plot import _figure

    fig = _figure(640, 440)
    ax = fig.subplots(1, 1)
    ax.loglog(x, err_max, "o-", color="k", label="max |η − η_lin| / A")
    ax.loglog(x, err_rms, "s--", color="tab:blue", label="rms / A (worst T)")
    ax.loglog(x, err_max[0] * (x / x[0]), ":", color="0.5", label="first order")
    ax.axhline(0.02, color="tab:red", lw=0.8, label="target 0.02 at h/40")
    ax.set_xlabel("l0 / h")
    ax.set_ylabel("error / A")
    ax.set_title(f"Small-amplitude Gaussian: observed order {order:.2f}", fontsize=10)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3, which="both")
    fig.savefig(path)


def study_paper_gaussian(source, out, level, threads=None, progress=None, reuse=False):
    paper = _case(source, "gaussian_michele", [])
    # coarse: the shipped h/10 variant (seconds), at the same three times
    case = paper if level == "full" else _case(source, "gaussian_michele_coarse", [])
    m = _validate(case, out / "paper_gaussian", reuse, T=MICHELE_T, threads=threads, progress=progress,
                 label=f"A = 0.045 m, l0 = {case.l0:g} m", second_order=True)
    return m, paper_gaussian_table(m, paper.l0)


def paper_gaussian_table(m, paper_l0):
    """Study 2's tables: against linear theory, then against second-order
    theory in the form of the paper's Table 2, with the target (in h) at the
    paper's resolution `paper_l0` and whether this run meets it."""
    worst = m["max_diff_second_order"]
    if m["l0"] == paper_l0:
        verdict = "met" if worst <= MICHELE_TARGET else "**not met**"
    else:
        verdict = f"the target is for l0 = {paper_l0:g} m, not this resolution"
    return (profile_table(m["profiles"])
            + "\nAgainst second-order theory (`mpe.reference.second_order_moving_bed`), "
              "the form of the paper's Table 2 (Δ = MPE − theory):\n\n"
            + second_order_table(m["profiles"])
            + f"\nTarget: |Δ crest| and |Δ trough| ≤ {MICHELE_TARGET:g} h against second order at the "
              f"paper's resolution (l0 = {paper_l0:g} m), where the paper's MPE reaches 0.002-0.006 h. "
              f"Here (l0 = {m['l0']:g} m) the largest is {worst:.4f} h: {verdict}.\n")


def study_lee(source, out, level, threads=None, progress=None, reuse=False):
    results, rows = {}, []
    for fr in LEE_FR if level == "full" else ["101"]:
        case = _case(source, f"lee_fr{fr}", LEE_CUT[level])
        m = _validate(case, out / f"lee_fr{fr}", reuse, threads=threads, progress=progress,
                     label=f"Lee et al., Fr = {int(fr) / 100:.2f}, l0 = {case.l0:g} m")
        results[fr] = m
        c = m["leading_crest"]
        rows.append([f"{c['Fr']:.2f}", f"{c['a_over_h']:.3f}", f"{c['speed']:.4f}",
                     f"{c['kdv_speed']:.4f}", f"{100 * c['speed_error']:+.2f} %",
                     f"{c['laitone_speed']:.4f}", f"{100 * c['speed_error_laitone']:+.2f} %", f"{c['body_speed']:.4f}"]
                    + [f"{g['gauge']}: {g['crest_mpe']:.3f} / {g['trough_mpe']:.3f}" for g in m["gauges"]])
    table = markdown_table(["Fr", "leading crest a/h", "crest speed (m/s)", "KdV speed (m/s)",
                            "speed error", "Laitone speed (m/s)", "error against Laitone",
                            "bump speed (m/s)", "gauges: crest / trough (η/h)"], rows)
    return results, table


def study_oscillating(source, out, level, threads=None, progress=None, reuse=False):
    over = [] if level == "full" else ["scene.l0=0.01", "time.end=5.0"]
    case = _case(source, "oscillating_long", over)
    m = _validate(case, out / "oscillating", reuse, T=[], threads=threads, progress=progress,
                 label=f"oscillating MSD, l0 = {case.l0:g} m")
    o = m["oscillation"]
    rows = [[name, *[f"{s['peaks'][n]['frequency']:.3f} Hz: {s['peaks'][n]['amplitude'] / case.depth:.2e}"
                     if n in s["peaks"] else "-" for n in (1, 2, 3)]]
            for name, s in o["spectra"].items()]
    table = markdown_table(["gauge", "peak near f (amplitude/h)", "near 2f", "near 3f"], rows)
    table += (f"\nRadiated wavelength: MPE {o['wavelength_mpe']:.4f} m, dispersion relation "
              f"{o['wavelength_dispersion']:.4f} m, error {100 * o['wavelength_error']:+.2f} % "
              f"({100 * o['wavelength_error_vs_linear_fit']:+.2f} % against the same fit to linear theory) "
              f"(the same fit to linear theory gives k = {o['k_linear_fit']:.3f} 1/m against "
              f"{o['k_dispersion']:.3f}).\n")
    return m, table


def study_sensitivity(source, out, level, threads=None, progress=None, reuse=False):
    n = 30 if level == "full" else 20
    extra = [] if level == "full" else ["scene.tank.length=3.5", "gauge.3.x=3.0", "time.end=0.6"]
    T = MICHELE_T if level == "full" else [1.05, 4.2]
    variants = SENSITIVITY if level == "full" else SENSITIVITY[:2]
    results, rows = {}, []
    for i, (label, over) in enumerate(variants):
        case = _case(source, "gaussian_small", [f"scene.l0={0.2 / n!r}"] + extra + over)
        try:
            m = _validate(case, out / f"sensitivity_{i}", reuse, T=T, threads=threads, progress=progress,
                          label=f"{label} (h/{n})")
        except _core.CaseError as e:  # a variant the scene cannot hold is a finding too
            results[label] = {"refused": str(e)}
            rows.append([label, "refused: " + str(e).split(": ", 1)[-1]] + [""] * (len(T) + 1))
            continue
        results[label] = m
        rows.append([label, f"{m['max_error_over_A']:.3f}",
                     *[f"{r['crest_diff']:+.4f} / {r['trough_diff']:+.4f}" for r in m["profiles"]],
                     f"{m['run']['wall_seconds']:.0f}"])
    table = markdown_table(["variant", "max err / A"] + [f"Δ crest / Δ trough (h), T = {t}" for t in T]
                           + ["wall s"], rows)
    return results, table


STUDIES = {
    "small_gaussian": ("1. Small-amplitude Gaussian against linear theory, convergence", study_small_gaussian),
    "paper_gaussian": ("2. The paper's Gaussian (A = 0.045 m)", study_paper_gaussian),
    "lee": ("3. Lee et al.'s sliding semi-ellipse: upstream solitons against KdV", study_lee),
    "oscillating": ("4. Oscillating MSD: spectrum and radiated wavelength", study_oscillating),
    "sensitivity": ("5. Sensitivity to the reconstructed choices (on study 1)", study_sensitivity),
}


def run_studies(source, out, *, only=None, level="full", threads=None, progress=None, reuse=False):
    """Run the studies into `out` (a directory per run); returns
    {name: (results, markdown table)} and writes out/<study>.json and .md."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    done = {}
    for name, (title, fn) in STUDIES.items():
        if only and name not in only:
            continue
        results, table = fn(Path(source), out, level, threads=threads, progress=progress, reuse=reuse)
        done[name] = (results, table)
        (out / f"{name}.md").write_text(f"## {title}\n\n{table}")
        (out / f"{name}.json").write_text(json.dumps(results, indent=1, default=float))
    return done


def copy_figures(run_dir: Path, docs: Path, prefix: str):
    """The PNGs of a run directory into docs/validation/, prefixed."""
    (docs / "validation").mkdir(parents=True, exist_ok=True)
    names = []
    run_dir = Path(run_dir)
    for png in [run_dir] if run_dir.suffix == ".png" else sorted(run_dir.glob("*.png")):
        target = docs / "validation" / f"{prefix}_{png.name}"
        shutil.copyfile(png, target)
        names.append(target.name)
    return names


def write_docs(out: Path, docs: Path):
    """docs/validation.md from every study found in `out` (its <study>.json
    and .md, in study order): tables and figures (PNG copies in
    docs/validation/), with docs/validation_findings.md (hand-written) first."""
    out, docs = Path(out), Path(docs)
    done = {name: (json.loads((out / f"{name}.json").read_text()),
                   (out / f"{name}.md").read_text().split("\n", 2)[2])
            for name in STUDIES if (out / f"{name}.json").exists()}
    docs.mkdir(parents=True, exist_ok=True)
    lines = ["# Validation", "",
             "Generated by `python -m mpe studies --docs docs` (the full studies, about 1.5 hours on "
             "2 cores); do not edit by hand: the discussion lives in `docs/validation_findings.md`, "
             "included below. Errors are relative to the still-water depth h (crests and troughs, "
             "the form of the paper's Tables 1 and 2) or to the bed amplitude A (whole profiles, "
             "max over the region the waves can have reached, 2 h clear of the walls). Linear "
             "theory is `mpe.reference.linear_moving_bed` for the same bed shape and motion; study 2 "
             "also compares with second-order theory, `mpe.reference.second_order_moving_bed`.", ""]
    findings = docs / "validation_findings.md"
    if findings.exists():
        lines += [findings.read_text().strip(), ""]
    run_dirs = {
        # the convergence plot, then the finest two resolutions' profiles
        "small_gaussian": lambda r: [("small", out / "small_convergence.png")]
                                    + [(f"small_{k.replace('/', '')}", out / f"small_{k.replace('/', '')}"
                                        / "profiles.png") for k in list(r["runs"])[-2:]],
        "paper_gaussian": lambda r: [("paper_gaussian", out / "paper_gaussian")],
        "lee": lambda r: [(f"lee_fr{fr}", out / f"lee_fr{fr}") for fr in r],
        "oscillating": lambda r: [("oscillating", out / "oscillating")],
        "sensitivity": lambda r: [],
    }
    for name, (results, table) in done.items():
        title = STUDIES[name][0]
        lines += [f"## {title}", "", table.strip(), ""]
        if name in ("paper_gaussian",):
            lines += ["Gauges:", "", _gauge_table(results), ""]
        if name == "lee":
            for fr, m in results.items():
                lines += [f"Gauges at Fr = {m['Fr']:.2f}:", "", _gauge_table(m), ""]
        for prefix, run_dir in run_dirs[name](results):
            for png in copy_figures(run_dir, docs, prefix):
                lines.append(f"![{prefix} {png}](validation/{png})")
            lines.append("")
    (docs / "validation.md").write_text("\n".join(lines))
    return docs / "validation.md"


def _gauge_table(m):
    return markdown_table(
        ["gauge", "X = (x - x_c)/h", "crest MPE", "crest linear", "trough MPE", "trough linear",
         "max err / A"],
        [[g["gauge"], f"{g['X']:.1f}", f"{g['crest_mpe']:.4f}", f"{g['crest_linear']:.4f}",
          f"{g['trough_mpe']:.4f}", f"{g['trough_linear']:.4f}", f"{g['max_error_over_A']:.3f}"]
         for g in m["gauges"]]).strip()
